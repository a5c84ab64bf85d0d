#!/usr/bin/env bash
# Fuzzes one loader: builds tests/fuzz/TARGET_fuzz with clang (libFuzzer,
# AddressSanitizer, UndefinedBehaviorSanitizer) in build-fuzz/ and runs it.
#
# Usage: scripts/fuzz.sh TARGET [SECONDS]    TARGET: scenario, pole_csv, model, stage or python
#        scripts/fuzz.sh [SECONDS]           (the scenario loader; default 60 s)
# Environment: CXX (default clang++-14, else clang++); FUZZ_SEED=N makes the run
# repeatable (libFuzzer -seed=N; CI uses it so a green run stays green).
# FUZZ_CPU=1 counts SECONDS as the fuzzer's own CPU time (user + system) instead of
# wall-clock time: on a shared machine a `nice`d run then still gets its full budget.
# The fuzzer is stopped with SIGINT when it has used SECONDS of CPU (an interrupted
# libFuzzer exits 72 after its final stats; that counts as success here).
# TARGET python fuzzes the Python module's argument conversion instead
# (tests/fuzz/python_args_fuzz.py under atheris, from PyPI into .venv/): the module is built
# in build-pyfuzz/ with -fsanitize=fuzzer-no-link and UBSan in trap mode (AMM_PYFUZZ).
# Seed corpus: tests/fuzz/corpus/TARGET/ (and scenarios/*.yaml for the scenario
# loader), copied to build-fuzz/corpus/TARGET (which keeps what the fuzzer adds between
# runs). Crashes land in build-fuzz/artifacts/TARGET/; reproduce one with
#   build-fuzz/tests/fuzz/TARGET_fuzz build-fuzz/artifacts/TARGET/crash-...
set -euo pipefail

target=scenario
case "${1:-}" in scenario | pole_csv | model | stage | python) target="$1"; shift ;; esac
seconds="${1:-60}"
case "$seconds" in '' | *[!0-9]*) echo "usage: $0 [scenario|pole_csv|model|stage|python] [SECONDS]" >&2; exit 2 ;; esac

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
fuzzer=()
if [[ "$target" == python ]]; then
  python="$root/.venv/bin/python3"
  if [[ ! -x "$python" ]]; then
    echo "fuzz.sh: $python not found (scripts/setup.sh makes it)" >&2
    exit 2
  fi
  if ! "$python" -c 'import atheris' 2>/dev/null; then
    "$python" -m pip install --quiet -r "$root/python/requirements-fuzz.txt"
  fi
  build="$root/build-pyfuzz"
  mkdir -p "$build"
  exec 9>"$build/.fuzz-build.lock"
  flock 9
  cmake -S "$root" -B "$build" "${generator[@]}" \
    -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAMM_PYFUZZ=ON -DAMM_PYTHON=ON \
    -DPython3_EXECUTABLE="$python" -DAMM_BUILD_TESTS=OFF -DAMM_BUILD_BENCHMARKS=OFF
  cmake --build "$build" --target amm_python -j "${JOBS:-2}"
  flock -u 9
  exec 9>&-
  export PYTHONPATH="$build/python"
  # atheris loads its libFuzzer privately; preloading its libFuzzer + UBSan runtime makes
  # the coverage callbacks the module calls (__sanitizer_cov_*) visible to the module.
  site="$("$python" -c 'import atheris; print(atheris.path())')"
  fuzzer=(env LD_PRELOAD="$site/ubsan_with_fuzzer.so" "$python" "$root/tests/fuzz/python_args_fuzz.py")
fi
# Several fuzz.sh may run at once (one per target): configuring and building take turns
# under a lock on the build folder (CMake's try-compiles share one scratch folder).
if [[ "$target" != python ]]; then
  mkdir -p "$build"
  exec 9>"$build/.fuzz-build.lock"
  flock 9
  cmake -S "$root" -B "$build" "${generator[@]}" \
    -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DAMM_FUZZ=ON -DAMM_BUILD_TESTS=OFF -DAMM_BUILD_BENCHMARKS=OFF
  cmake --build "$build" --target "${target}_fuzz" -j "${JOBS:-2}"
  flock -u 9
  exec 9>&-
  fuzzer=("$build/tests/fuzz/${target}_fuzz")
fi

corpus="$build/corpus/$target"
artifacts="$build/artifacts/$target"
mkdir -p "$corpus" "$artifacts"
if compgen -G "$root/tests/fuzz/corpus/$target/*" >/dev/null; then cp "$root/tests/fuzz/corpus/$target"/* "$corpus/"; fi
extra=()
if [[ "$target" == scenario ]]; then
  cp "$root"/scenarios/*.yaml "$corpus/"
  extra=(-dict="$root/tests/fuzz/scenario.dict" -max_len=16384)
elif [[ "$target" == pole_csv ]]; then
  extra=(-dict="$root/tests/fuzz/pole_csv.dict" -max_len=8192)
elif [[ "$target" == python ]]; then
  extra=(-max_len=4096)
else
  extra=(-max_len=65536)
fi

seed_args=()
if [[ -n "${FUZZ_SEED:-}" ]]; then seed_args=(-seed="$FUZZ_SEED"); fi

cd "$build"
# libFuzzer's per-input timeout is wall-clock time: a `nice`d fuzzer on a busy machine can
# wait longer than 10 s for the CPU on an input that takes 0.1 s (it happened: both
# "timeouts" of the first CPU-budget runs ran in 0.1 s alone), so with FUZZ_CPU=1 an
# input gets 600 s and the final stats' slowest_unit_time_sec shows the real maximum.
timeout=10
if [[ "${FUZZ_CPU:-0}" == 1 ]]; then timeout=600; fi
fuzzer+=("${seed_args[@]}" "${extra[@]}"
        -artifact_prefix="$artifacts/" -timeout="$timeout" -rss_limit_mb=2048 -print_final_stats=1)
if [[ "${FUZZ_CPU:-0}" != 1 ]]; then
  exec "${fuzzer[@]}" -max_total_time="$seconds" "$corpus"
fi

# CPU budget: wall time is left open (a day at most); the watchdog reads the fuzzer's
# utime + stime from /proc/PID/stat (fields 14 and 15, in clock ticks).
"${fuzzer[@]}" -max_total_time=86400 -interrupted_exitcode=72 "$corpus" &
pid=$!
# (A shell started in the background ignores SIGINT and cannot trap it; the fuzzer still
# takes SIGINT itself, so `kill -INT` the fuzzer to stop such a run early.)
trap 'kill -INT "$pid" 2>/dev/null; wait "$pid"; exit 130' INT TERM
ticks="$(getconf CLK_TCK)"
used=0
while kill -0 "$pid" 2>/dev/null; do
  if read -r -a stat 2>/dev/null < "/proc/$pid/stat"; then
    # The command field is "(name)" without spaces, so the fields split cleanly.
    used=$(( (stat[13] + stat[14]) / ticks ))
    if (( used >= seconds )); then
      echo "fuzz.sh: ${used} s of CPU used; stopping the fuzzer" >&2
      kill -INT "$pid" 2>/dev/null || true
      break
    fi
  fi
  sleep 5
done
status=0
wait "$pid" || status=$?
echo "fuzz.sh: ${target}: about ${used:-0} s of CPU (read every 5 s), exit status ${status}" >&2
if (( status == 72 )); then status=0; fi
exit "$status"
