#!/usr/bin/env bash
# The Debian package as a user gets it: builds tnav_VERSION_ARCH.deb with CPack from the release
# build, installs it with `apt-get install ./tnav_*.deb` (which pulls the runtime dependencies the
# package names), runs `tnav --version` and `tnav demo` from PATH in a temporary directory, then
# removes it and checks that none of its files is left. Needs root (or sudo); changes the system's
# packages, which is why it is a step of .ci/run and not a test of the suite.
#   bash scripts/package-test.sh [BUILD_DIR]   (default: build/release, built if missing)
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build/release}"
if [ ! -x "$build/app/tnav" ]; then
  bash scripts/build.sh release
fi
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

echo "package-test: cpack"
cpack --config "$build/CPackConfig.cmake" -B "$work/deb" >"$work/cpack.log" 2>&1 || { cat "$work/cpack.log"; exit 1; }
deb=("$work"/deb/tnav_*_*.deb)
[ -f "${deb[0]}" ] || { echo "package-test: cpack made no tnav_*.deb" >&2; exit 1; }
dpkg-deb --field "${deb[0]}" Package Version Architecture Depends

echo "package-test: apt-get install ./$(basename "${deb[0]}")"
cp "${deb[0]}" "$work/"
(cd "$work" && DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "./$(basename "${deb[0]}")")
dpkg -L tnav | sort >"$work/files"

# A fresh system's PATH, so that a tnav under ~/.local (the quick start's) is not the one run.
export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
installed="$(command -v tnav)"
[ "$installed" = /usr/bin/tnav ] || { echo "package-test: tnav on PATH is '$installed' (expected /usr/bin/tnav)" >&2; exit 1; }
tnav --version
man -w tnav-locate >/dev/null 2>&1 || [ -f /usr/share/man/man1/tnav-locate.1 ] || { echo "package-test: no man page tnav-locate" >&2; exit 1; }
(cd "$work" && mkdir run && cd run && tnav demo | tail -3)

echo "package-test: apt-get remove tnav"
DEBIAN_FRONTEND=noninteractive $sudo apt-get remove -y -qq tnav
if dpkg-query -W -f='${Status}' tnav 2>/dev/null | grep -q 'ok installed'; then
  echo "package-test: tnav is still installed after the removal" >&2
  exit 1
fi
left=0
while read -r f; do
  # dpkg -L lists the directories too; the shared ones (/usr, /usr/bin, ...) stay, tnav's own go.
  case "$f" in
    /usr/share/tnav*|/usr/share/doc/tnav*) [ -e "$f" ] && { echo "left behind: $f" >&2; left=1; } ;;
    *) [ -f "$f" ] && { echo "left behind: $f" >&2; left=1; } ;;
  esac
done <"$work/files"
[ "$left" -eq 0 ] || exit 1
# tnav has no configuration files, so nothing stays for a purge either; dpkg forgets it.
$sudo dpkg --purge tnav >/dev/null 2>&1 || true
if dpkg-query -W tnav >/dev/null 2>&1; then
  echo "package-test: dpkg still knows tnav after the removal: $(dpkg-query -W -f='${Status}' tnav)" >&2
  exit 1
fi
echo "package-test: installed, ran and purged; $(grep -c . "$work/files") paths, none left"
