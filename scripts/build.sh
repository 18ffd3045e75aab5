#!/usr/bin/env bash
# Installs what is missing, then configures and builds one CMake preset (default: release).
#   bash scripts/build.sh [release|debug|asan]
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-release}"
bash scripts/install-deps.sh
cmake --preset "$preset"
cmake --build --preset "$preset"
