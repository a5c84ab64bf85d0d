#!/usr/bin/env bash
# The README's first command: install, build, and run the built-in quick scenario.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
# Only what the demo needs: the program, then the Python module when it is configured
# (tests and benchmarks build in scripts/test.sh), so a first result comes sooner.
TARGETS=amm scripts/build.sh build
if grep -q '^AMM_PYTHON:BOOL=ON' build/CMakeCache.txt; then TARGETS=amm_python scripts/build.sh build; fi
build/amm run "$@"
