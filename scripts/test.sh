#!/usr/bin/env bash
# The README's second command: install, build, and run the whole test suite.
# scripts/test.sh [BUILD_DIR] [extra cmake arguments...]
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-build}"
shift || true
scripts/setup.sh
scripts/build.sh "$dir" "$@"
# setup.sh made .venv with gymnasium, stable-baselines3, sb3-contrib and torch: the RL
# tests (tests/python/test_rl.py) fail rather than skip when one is missing.
export AMM_REQUIRE_RL=1
ctest --test-dir "$dir" --output-on-failure -j "${JOBS:-2}"
# The Python suite (tests/python/) is the ctest entry python_pytest when the module is
# built (AMM_PYTHON, on when pybind11 is found); pytest collecting nothing fails it.
if ctest --test-dir "$dir" -N -R '^python_pytest$' | grep -q 'Total Tests: 1'; then
  echo "test: the Python suite ran as ctest's python_pytest"
else
  echo "test: the Python module is not built (AMM_PYTHON=OFF): no Python tests ran"
fi
