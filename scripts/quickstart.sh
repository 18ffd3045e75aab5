#!/usr/bin/env bash
# Installs what is missing, builds tnav, installs it under a prefix (default ~/.local, or $PREFIX)
# so that `tnav` is on PATH, and runs `tnav demo` from there: a simulated survey of the paper's
# scenario (observer at 45 N 126 E, two reference points 400 m away, a dozen static targets within
# 1 km, one moving target) imported into a project file, calibrated, and compared with the truth.
#   bash scripts/quickstart.sh [DIR]   (default: tnav-demo, beside the checkout's root)
#   PREFIX=/opt/tnav bash scripts/quickstart.sh
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-tnav-demo}"
prefix="${PREFIX:-$HOME/.local}"
bash scripts/build.sh release
cmake --install build/release --prefix "$prefix" >/dev/null
echo
echo "installed: $prefix/bin/tnav (man pages under $prefix/share/man, examples under $prefix/share/tnav/examples)"
case ":$PATH:" in
  *":$prefix/bin:"*) echo "tnav is on PATH: $(command -v tnav)" ;;
  *) echo "to have tnav on PATH: export PATH=\"$prefix/bin:\$PATH\" (e.g. in ~/.profile)" ;;
esac
echo
echo "\$ tnav demo --out $out"
"$prefix/bin/tnav" demo --out "$out"
