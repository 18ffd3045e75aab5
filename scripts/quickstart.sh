#!/usr/bin/env bash
# Installs what is missing, builds tnav, and runs its main job on the paper's scenario: an observer
# at 45 N 126 E (200 m above the ellipsoid) lasing a target 1 km away at heading 30 deg, pitch 2 deg.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh release
tnav=build/release/app/tnav
echo
echo "\$ tnav locate --observer 45,126,200 --heading 30 --pitch 2 --range 1000"
"$tnav" locate --observer 45,126,200 --heading 30 --pitch 2 --range 1000
echo
echo "\$ tnav inverse --from 45,126,200 --to 45.0077875635,126.0063381712,234.977857"
"$tnav" inverse --from 45,126,200 --to 45.0077875635,126.0063381712,234.977857
