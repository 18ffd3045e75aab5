#!/usr/bin/env bash
# Installs what is missing, builds one preset (default: release) and runs the whole test suite.
#   bash scripts/test.sh [release|debug|asan] [extra ctest arguments, e.g. -LE viz]
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-release}"
shift || true
bash scripts/build.sh "$preset"
ctest --preset "$preset" "$@"
