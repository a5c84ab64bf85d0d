#!/usr/bin/env bash
# The README's second command: install, build, and run the whole test suite.
# scripts/test.sh [BUILD_DIR] [extra cmake arguments...]
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-build}"
shift || true
scripts/setup.sh
scripts/build.sh "$dir" "$@"
ctest --test-dir "$dir" --output-on-failure -j "${JOBS:-2}"
