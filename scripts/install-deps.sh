#!/usr/bin/env bash
# Installs the Debian 12 packages tnav needs to build, test and render, and only the missing ones.
# Idempotent: a second run installs nothing. Needs root (or sudo) and Debian's package registry.
set -euo pipefail

packages=(
  # build
  build-essential cmake ninja-build pkg-config ccache
  # the Debian package (cpack's DEB generator: dpkg-shlibdeps) and the man pages' check (groff)
  dpkg-dev groff-base
  # libraries (Debian packages only: docs/developer-guide.md, "Conventions of the code")
  libvtk9-dev libeigen3-dev libgeographiclib-dev libsqlite3-dev
  libcli11-dev nlohmann-json3-dev libfmt-dev libhwy-dev
  # the survey shell's line editing and history
  libedit-dev
  # terrain and imagery under the scene (any raster GDAL reads)
  libgdal-dev
  # CoT: the TAK data package (minizip), name-based uids, tls:// and the report's
  # SHA-256 (OpenSSL); the tests' schema
  # check (xmllint) and test certificates (openssl)
  libminizip-dev libssl-dev libxml2-utils openssl
  # the geoid model (EGM96's grid, egm96_15.gtx, read through PROJ)
  libproj-dev proj-data
  # cs2cs, the independent check of the coordinate reference systems (tests/cli/test_crs.py)
  proj-bin
  # GeoConvert, GeographicLib's own reader of degrees-minutes-seconds (tests/cli/test_crs_units.py)
  geographiclib-tools
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev python3 python3-pymap3d python3-numpy
  # the live-source test of gpsd:// (gpsd reading a fake device on a socat pseudo-terminal pair)
  gpsd socat
  # GeoPackage clients the storage tests check the project file with (ogrinfo, ogr2ogr, validate_gpkg)
  gdal-bin python3-gdal sqlite3
  # QGIS (its Python API, headless): the test that the layers open with their default styles
  python3-qgis qgis-providers
  # the report opened, printed to PDF and read back as a client would (headless Chromium, pdftotext)
  chromium poppler-utils
  # fuzzing (scripts/fuzz.sh): clang with libFuzzer and the sanitizer runtimes
  clang libclang-rt-14-dev
  # tnav push and pull (libpq), and their test's throwaway PostgreSQL server with PostGIS
  libpq-dev postgresql-15 postgresql-15-postgis-3
  # off-screen rendering (EGL surfaceless on Mesa's llvmpipe) and windows under Xvfb
  libegl-dev libegl1-mesa-dev libgl1-mesa-dri libglvnd-dev libx11-dev xvfb xauth
  # the viewer's window tests send it real X events (pointer, wheel, keys)
  xdotool
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
echo "install-deps: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
