#!/usr/bin/env bash
# The browser test of `amm render --html` (ctest: browser.viewer):
#   tests/browser/run.sh AMM_BIN OUT_DIR
# Renders test episode 0 of the quick scenario cut to 25 steps (the reference policy
# `forward`: no training) as a viewer page and a trace, lists its poles and the poles each
# step's scan hits, and runs viewer_test.mjs in headless Chromium. Needs node, Debian's
# chromium and Playwright installed here by scripts/setup.sh (npm ci in tests/browser/,
# no browser download). Anything missing is a failure that says what to do, never a
# silent pass.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
[ $# -eq 2 ] || { echo "usage: tests/browser/run.sh AMM_BIN OUT_DIR" >&2; exit 2; }
amm="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
mkdir -p "$2"
out="$(cd "$2" && pwd)"
fail() { echo "browser test: FAIL: $*" >&2; exit 1; }
command -v node >/dev/null 2>&1 || fail "node is not installed (scripts/setup.sh installs it)"
chromium="${AMM_CHROMIUM:-/usr/bin/chromium}"
[ -x "$chromium" ] || fail "no Chromium at $chromium (scripts/setup.sh installs Debian's chromium; AMM_CHROMIUM overrides)"
want="$(node -p "require('$here/package.json').devDependencies.playwright")"
have="$(node -p "try { require('$here/node_modules/playwright/package.json').version } catch (e) { '' }")"
[ "$have" = "$want" ] || fail "Playwright $want is not installed in $here/node_modules (found '${have:-nothing}'):" \
  "run scripts/setup.sh, which runs 'npm ci' there (the npm registry must be reachable)"
scenario="$here/../../scenarios/quick.yaml"
set=(--set episode.steps=25)  # 26 steps: a scan per step below takes ~0.5 s
"$amm" render "$scenario" "${set[@]}" --method forward --episode test:0 -q --html "$out/episode.html" --trace "$out/episode.csv"
"$amm" poles "$scenario" "${set[@]}" --env test:0 > "$out/poles.csv"
# The poles each step's scan hits, by `amm scan` at the trace's true pose (the quick
# scenario has no sensor noise): what the screenshots must show as detected.
echo "step,pole" > "$out/hits.csv"
tail -n +2 "$out/episode.csv" | while IFS=, read -r step x y heading _; do
  "$amm" scan "$scenario" "${set[@]}" --env test:0 --pose "$x,$y,$heading" | awk -F, -v t="$step" 'NR > 1 && $6 >= 0 { print t "," $6 }' | sort -u >> "$out/hits.csv"
done
cd "$here"
node viewer_test.mjs "$out/episode.html" "$out/episode.csv" "$out/poles.csv" "$out/hits.csv" "$out"
