#!/usr/bin/env bash
# Configures and builds amm: scripts/build.sh [BUILD_DIR] [extra cmake arguments...]
# Default BUILD_DIR is build/ (Release). Uses Ninja when present, 2 jobs unless JOBS is set;
# everything unless TARGETS is set.
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-build}"
shift || true
gen=()
if command -v ninja >/dev/null 2>&1; then gen=(-G Ninja); fi
if [ ! -f "$dir/CMakeCache.txt" ]; then
  cmake -S . -B "$dir" "${gen[@]}" -DCMAKE_BUILD_TYPE=Release "$@"
elif [ $# -gt 0 ]; then
  cmake -S . -B "$dir" "$@"
fi
# TARGETS (space separated) builds only those, e.g. TARGETS="amm amm_python" (scripts/demo.sh).
targets=()
for t in ${TARGETS:-}; do targets+=(--target "$t"); done
cmake --build "$dir" -j "${JOBS:-2}" "${targets[@]}"
