#!/usr/bin/env bash
# MPI tests (registered by tests/CMakeLists.txt when AMM_MPI is on and mpirun exists):
#   mpi_test.sh AMM MPIRUN run N     `mpirun -n N amm run` equals a one-process run, byte for byte
#   mpi_test.sh AMM MPIRUN sweep     `mpirun -n 2 amm sweep` equals a one-process sweep; a re-run reuses it
#   mpi_test.sh AMM MPIRUN fail      a failing rank (or rank 0's unwritable folder) stops every rank
#   mpi_test.sh AMM MPIRUN interrupt Ctrl-C on mpirun stops every rank (130); the re-run resumes
set -uo pipefail
amm="$1"; mpirun="$2"; mode="$3"; n="${4:-2}"
here="$(cd "$(dirname "$0")" && pwd)"
work="$(mktemp -d "${TMPDIR:-/tmp}/amm_mpi_test.XXXXXX")"
trap 'rm -rf "$work"' EXIT
mpi=("$mpirun" --allow-run-as-root --oversubscribe --quiet)
fail() { echo "FAIL: $*" >&2; exit 1; }

# Every file of two output folders equal (summary.json without its wall times; videos
# carry encoder timestamps and are not compared).
same_outputs() {
  local a="$1" b="$2"
  diff <(cd "$a" && find . -type f ! -name '*.mp4' | sort) <(cd "$b" && find . -type f ! -name '*.mp4' | sort) ||
    fail "$a and $b hold different files"
  while read -r f; do
    if [ "$(basename "$f")" = summary.json ]; then
      cmp <(sed -E 's/, "seconds": \{[^}]*\}//; /"seconds_total"/d' "$a/$f") \
          <(sed -E 's/, "seconds": \{[^}]*\}//; /"seconds_total"/d' "$b/$f") || fail "$f differs"
    else
      cmp "$a/$f" "$b/$f" || fail "$f differs"
    fi
  done < <(cd "$a" && find . -type f ! -name '*.mp4' | sort)
}

case "$mode" in
  run)
    "$amm" run "$here/tiny.yaml" --seeds 2 --out "$work/one" --threads 2 --quiet || fail "one-process run"
    "${mpi[@]}" -n "$n" "$amm" run "$here/tiny.yaml" --seeds 2 --out "$work/many" --threads 1 --quiet ||
      fail "mpirun -n $n"
    same_outputs "$work/one" "$work/many"
    # Resuming under MPI from a half-finished folder gives the same bytes again.
    # (two of the unit's four method stages gone, and one of their models)
    rm -f "$work/many/stages/small_circle__seed6__lmd_code.test.csv" "$work/many/stages/small_circle__seed6__random.test.csv" \
      "$work/many/models/small_circle__lmd_code__seed6.ammmodel"
    "${mpi[@]}" -n "$n" "$amm" run "$here/tiny.yaml" --seeds 2 --out "$work/many" --threads 1 --quiet --no-figures ||
      fail "resumed mpirun -n $n"
    same_outputs "$work/one" "$work/many"
    ;;
  sweep)
    "$amm" sweep "$here/tiny_sweep.yaml" --out "$work/one" --quiet || fail "one-process sweep"
    "${mpi[@]}" -n 2 "$amm" sweep "$here/tiny_sweep.yaml" --out "$work/many" --quiet || fail "mpirun -n 2 sweep"
    same_outputs "$work/one" "$work/many"
    head -1 "$work/one/sweep.csv" | grep -q '^point,overrides,layout,method,seeds,detected_final,detected_lo,detected_hi,' ||
      fail "sweep.csv header"
    [ "$(wc -l < "$work/one/sweep.csv")" -eq $((1 + 4 * 2)) ] || fail "sweep.csv rows"
    # A re-run reuses every point's stages (nothing recomputed: it is quick and equal).
    "${mpi[@]}" -n 2 "$amm" sweep "$here/tiny_sweep.yaml" --out "$work/many" --quiet || fail "re-run sweep"
    same_outputs "$work/one" "$work/many"
    ;;
  fail)
    # A rank other than 0 fails while training: every rank stops, exit status non-zero,
    # the message on one line.
    AMM_FAIL_RANK=1 "${mpi[@]}" -x AMM_FAIL_RANK -n 3 "$amm" run "$here/tiny.yaml" --out "$work/f1" --quiet \
      > "$work/out1" 2> "$work/err1"
    status=$?
    [ "$status" -ne 0 ] || fail "a failing rank gave exit status 0"
    grep -c '^amm: ' "$work/err1" | grep -qx 1 || { cat "$work/err1"; fail "expected one amm line on stderr"; }
    grep -q '^amm: error: rank 1: injected failure' "$work/err1" || { cat "$work/err1"; fail "message"; }
    # Rank 0 cannot write its output folder (a regular file is in the way).
    touch "$work/file"
    "${mpi[@]}" -n 2 "$amm" run "$here/tiny.yaml" --out "$work/file/out" --quiet 2> "$work/err2"
    status=$?
    [ "$status" -ne 0 ] || fail "unwritable folder: exit status 0"
    grep -c '^amm: ' "$work/err2" | grep -qx 1 || { cat "$work/err2"; fail "expected one amm line on stderr"; }
    # A bad scenario override: rank 0 reports it, every rank exits 2.
    "${mpi[@]}" -n 2 "$amm" run "$here/tiny.yaml" --set episode.steps=-1 --out "$work/f3" --quiet 2> "$work/err3"
    status=$?
    [ "$status" -eq 2 ] || { cat "$work/err3"; fail "bad override: exit status $status, expected 2"; }
    grep -c '^amm: ' "$work/err3" | grep -qx 1 || { cat "$work/err3"; fail "expected one amm line on stderr"; }
    grep -q "^amm: --set episode.steps=-1: " "$work/err3" || { cat "$work/err3"; fail "override message"; }
    # A bad sweep file: file:line:col.
    printf 'scenario: tiny.yaml\npoints:\n  - [episode.steps=abc]\n' > "$work/bad_sweep.yaml"
    cp "$here/tiny.yaml" "$work/"
    "${mpi[@]}" -n 2 "$amm" sweep "$work/bad_sweep.yaml" --out "$work/f4" --quiet 2> "$work/err4"
    status=$?
    [ "$status" -eq 2 ] || { cat "$work/err4"; fail "bad sweep: exit status $status, expected 2"; }
    grep -q "^amm: $work/bad_sweep.yaml:3:5: point 0: --set episode.steps=abc: " "$work/err4" ||
      { cat "$work/err4"; fail "sweep message"; }
    ;;
  interrupt)
    long=(--set domain_shift.test_environments=150)
    # AMM_TEST_HOLD_AFTER_STAGE: rank 0 waits after writing the first stage until it is
    # interrupted, so the Ctrl-C always lands in a half-finished run, however loaded the
    # machine is (it used to race the remaining units).
    setsid env AMM_TEST_HOLD_AFTER_STAGE=1 "${mpi[@]}" -x AMM_TEST_HOLD_AFTER_STAGE -n 2 "$amm" run \
      "$here/tiny.yaml" "${long[@]}" --seeds 2 --out "$work/int" --threads 1 --quiet --no-figures 2> "$work/err" &
    pid=$!
    # Interrupt once the first unit's stage is written (three units remain).
    for _ in $(seq 3000); do
      compgen -G "$work/int/stages/*.test.csv" > /dev/null && break
      sleep 0.1
    done
    kill -INT -- "-$pid"  # Ctrl-C: the foreground process group (mpirun; its ranks have their own)
    wait "$pid"
    status=$?
    # Every rank stops and exits 130; Open MPI's mpirun itself reports 1 after a SIGINT
    # (it cannot forward one), srun passes the 130 on (docs/SCALING.md).
    [ "$status" -eq 130 ] || [ "$status" -eq 1 ] || { cat "$work/err"; fail "Ctrl-C: exit status $status"; }
    grep -q '^amm: interrupted' "$work/err" || { cat "$work/err"; fail "Ctrl-C: rank 0 was not interrupted"; }
    [ -n "$(ls "$work/int/stages")" ] && [ ! -f "$work/int/summary.json" ] || fail "Ctrl-C: expected a half-finished run"
    "${mpi[@]}" -n 2 "$amm" run "$here/tiny.yaml" "${long[@]}" --seeds 2 --out "$work/int" --threads 1 --quiet \
      --no-figures || fail "resume after Ctrl-C"
    "$amm" run "$here/tiny.yaml" "${long[@]}" --seeds 2 --out "$work/one" --threads 2 --quiet --no-figures ||
      fail "one-process run"
    same_outputs "$work/one" "$work/int"
    ;;
  *) fail "unknown mode $mode" ;;
esac
echo "ok: $mode $n"
