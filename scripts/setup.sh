#!/usr/bin/env bash
# Installs the Debian packages amm needs (idempotent: installs only what is missing), the
# browser test's npm package (tests/browser/), then the Python environment .venv/
# (docs/PYTHON.md, "The interpreter"). Runs apt-get as root, or through sudo otherwise.
# AMM_NO_VENV=1 skips the venv.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config git
  libbox2d-dev libeigen3-dev libyaml-cpp-dev libcli11-dev libnanoflann-dev
  libopencv-dev libosmesa6-dev libcairo2-dev fonts-dejavu-core
  libxml2-dev poppler-utils librsvg2-bin
  libfaiss-dev libopenblas0-pthread libopenblas-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang libclang-rt-14-dev libomp-dev clang-format clang-tidy
  pybind11-dev python3-dev python3-numpy python3-pytest python3-venv python3-torch python3-yaml
  libopenmpi-dev openmpi-bin
  chromium
)
# node and npm (the browser test, tests/browser/): Debian's, unless a node is installed
# already (a NodeSource nodejs carries its own npm and conflicts with Debian's npm).
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  PACKAGES+=(nodejs npm)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
else
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

cd "$(dirname "$0")/.."
# Playwright for the browser test, pinned by tests/browser/package-lock.json; it drives
# Debian's chromium, so no browser is downloaded. Without the npm registry this fails
# loudly here, and the ctest browser.viewer fails saying what is missing.
want="$(node -p "require('./tests/browser/package.json').devDependencies.playwright")"
have="$(node -p "try { require('./tests/browser/node_modules/playwright/package.json').version } catch (e) { '' }")"
if [ "$have" = "$want" ]; then
  echo "setup: Playwright $want present (tests/browser/node_modules)"
elif ! (cd tests/browser && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund); then
  echo "setup: ERROR: npm ci in tests/browser failed (is the npm registry reachable?): the browser test will fail" >&2
fi

if [ "${AMM_NO_VENV:-0}" = 1 ]; then exit 0; fi
scripts/setup_venv.sh
