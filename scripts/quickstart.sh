#!/usr/bin/env bash
# Installs what is missing, builds tnav, and runs `tnav demo`: a simulated survey of the paper's
# scenario (observer at 45 N 126 E, two reference points 400 m away, a dozen static targets within
# 1 km, one moving target) imported into a project file, calibrated, and compared with the truth.
#   bash scripts/quickstart.sh [DIR]   (default: tnav-demo, beside the checkout's root)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-tnav-demo}"
bash scripts/build.sh release
echo
echo "\$ tnav demo --out $out"
build/release/app/tnav demo --out "$out"
