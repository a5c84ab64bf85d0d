#!/usr/bin/env bash
# Fuzzes the scenario loader: builds tests/fuzz/scenario_fuzz with clang (libFuzzer,
# AddressSanitizer, UndefinedBehaviorSanitizer) in build-fuzz/ and runs it.
#
# Usage: scripts/fuzz.sh [SECONDS]     (default 60)
# Environment: CXX (default clang++-14, else clang++); FUZZ_SEED=N makes the run
# repeatable (libFuzzer -seed=N; CI uses it so a green run stays green).
# Seed corpus: scenarios/*.yaml, copied to build-fuzz/corpus (which keeps what the
# fuzzer adds between runs). Crashes land in build-fuzz/artifacts/; reproduce one with
#   build-fuzz/tests/fuzz/scenario_fuzz build-fuzz/artifacts/crash-...
set -euo pipefail

seconds="${1:-60}"
case "$seconds" in '' | *[!0-9]*) echo "usage: $0 [SECONDS]" >&2; exit 2 ;; esac

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build-fuzz"
cxx="${CXX:-$(command -v clang++-14 || command -v clang++ || true)}"
if [[ -z "$cxx" ]]; then
  echo "fuzz.sh: clang++ not found (apt-get install clang-14 libclang-rt-14-dev)" >&2
  exit 2
fi
if ! grep -q 'tests/fuzz' "$root/CMakeLists.txt"; then
  echo "fuzz.sh: the top-level CMakeLists.txt does not add tests/fuzz;" \
       "add: if(AMM_FUZZ) add_subdirectory(tests/fuzz) endif()" >&2
  exit 2
fi

generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
cmake -S "$root" -B "$build" "${generator[@]}" \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DAMM_FUZZ=ON -DAMM_BUILD_TESTS=OFF -DAMM_BUILD_BENCHMARKS=OFF
cmake --build "$build" --target scenario_fuzz -j "${JOBS:-2}"

mkdir -p "$build/corpus" "$build/artifacts"
cp "$root"/scenarios/*.yaml "$build/corpus/"

seed_args=()
if [[ -n "${FUZZ_SEED:-}" ]]; then seed_args=(-seed="$FUZZ_SEED"); fi

cd "$build"
exec "$build/tests/fuzz/scenario_fuzz" "${seed_args[@]}" \
  -max_total_time="$seconds" \
  -dict="$root/tests/fuzz/scenario.dict" \
  -artifact_prefix="$build/artifacts/" \
  -max_len=16384 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  "$build/corpus"
