#!/usr/bin/env bash
# The README's first command: install, build, and run the built-in quick scenario.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh build
build/amm run "$@"
