#!/usr/bin/env bash
# Lint (.ci/run runs it first): the formatting of every tracked C++ file against
# .clang-format, then clang-tidy (.clang-tidy's checks) on the C++ sources changed since
# LINT_BASE (default: the previous commit), using BUILD_DIR's compile_commands.json.
#
# Usage: scripts/lint.sh [BUILD_DIR] [cmake arguments...]   (default build/; configured,
#        with those arguments, if it has no compile_commands.json yet)
# Environment: LINT_BASE=REV (e.g. origin/main, or the first commit of a branch);
# LINT_ALL=1 runs clang-tidy on every source instead (slow: minutes per file with OpenCV).
# Fix the formatting with: git ls-files '*.cpp' '*.h' | xargs clang-format -i
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-build}"

echo "lint: clang-format ($(clang-format --version | head -1))"
git ls-files -z '*.cpp' '*.h' | xargs -0 clang-format --dry-run --Werror

# clang-tidy needs the compile commands only (no generated sources): configure, do not build.
shift || true
if [[ ! -f "$dir/compile_commands.json" ]]; then
  gen=()
  if command -v ninja >/dev/null 2>&1; then gen=(-G Ninja); fi
  cmake -S . -B "$dir" "${gen[@]}" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
fi
base="${LINT_BASE:-HEAD~1}"
if [[ "${LINT_ALL:-0}" == 1 ]]; then
  mapfile -t files < <(git ls-files '*.cpp')
elif git rev-parse -q --verify "$base^{commit}" >/dev/null; then
  mapfile -t files < <(git diff --name-only --diff-filter=ACMR "$base" -- '*.cpp')
else
  files=()
fi
# Only files the build compiles (compile_commands.json names them by absolute path).
tidy=()
for f in "${files[@]}"; do
  if grep -q "\"file\": \"$PWD/$f\"" "$dir/compile_commands.json"; then tidy+=("$f"); fi
done
echo "lint: clang-tidy on ${#tidy[@]} changed source file(s) (since $base)"
status=0
for f in "${tidy[@]}"; do
  clang-tidy -p "$dir" --quiet --warnings-as-errors='*' --extra-arg=-Wno-unknown-warning-option "$f" 2>/dev/null || status=1
done
exit "$status"
