#!/usr/bin/env bash
# Installs the Debian packages amm needs (idempotent: installs only what is missing), then
# the Python environment .venv/ (docs/PYTHON.md, "The interpreter"). Runs apt-get as root,
# or through sudo otherwise. AMM_NO_VENV=1 skips the venv.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config git
  libbox2d-dev libeigen3-dev libyaml-cpp-dev libcli11-dev libnanoflann-dev
  libopencv-dev libosmesa6-dev
  libfaiss-dev libopenblas0-pthread libopenblas-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang libclang-rt-14-dev libomp-dev
  pybind11-dev python3-dev python3-numpy python3-pytest python3-venv python3-torch python3-yaml
  libopenmpi-dev openmpi-bin
)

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

if [ "${AMM_NO_VENV:-0}" = 1 ]; then exit 0; fi
cd "$(dirname "$0")/.."
scripts/setup_venv.sh
