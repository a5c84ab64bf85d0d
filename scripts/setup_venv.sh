#!/usr/bin/env bash
# Creates (or completes) the project's Python environment .venv/ (docs/PYTHON.md, "The
# interpreter"): a venv of Debian's /usr/bin/python3 with --system-site-packages, so that
# Debian's python3-numpy, python3-torch (CPU) and python3-pytest are visible, plus the
# PyPI packages of python/requirements-rl.txt. CMake builds the module for this
# interpreter, and ctest's python_pytest runs with it. Idempotent: a complete venv is
# left alone (one `import` check).
set -euo pipefail
cd "$(dirname "$0")/.."
venv=.venv
py=$venv/bin/python3
check='import numpy, torch, pytest, gymnasium, stable_baselines3, sb3_contrib, pandas, matplotlib'
if [ -x "$py" ] && "$py" -c "$check" 2>/dev/null; then
  echo "setup: $venv complete ($("$py" -c 'import gymnasium, stable_baselines3 as s, sb3_contrib as c, torch; print("gymnasium", gymnasium.__version__, "stable-baselines3", s.__version__, "sb3-contrib", c.__version__, "torch", torch.__version__)'))"
  exit 0
fi
if [ ! -x "$py" ]; then
  echo "setup: creating $venv (/usr/bin/python3, --system-site-packages)"
  /usr/bin/python3 -m venv --system-site-packages "$venv"
fi
# NumPy stays Debian's (torch and the other Debian modules are built against it).
constraints=$(mktemp)
trap 'rm -f "$constraints"' EXIT
echo "numpy==$("$py" -c 'import numpy; print(numpy.__version__)')" > "$constraints"
"$py" -m pip install -q --disable-pip-version-check -c "$constraints" -r python/requirements-rl.txt
# stable-baselines3 and sb3-contrib without their declared dependencies: they ask for
# torch>=1.13, which pip does not see in Debian's build (it calls itself 1.13.0a0), and
# would pull the ~3 GB CUDA wheel from PyPI instead. Their other dependencies are in
# requirements-rl.txt.
"$py" -m pip install -q --disable-pip-version-check --no-deps -r python/requirements-sb3.txt
"$py" -c "$check"
echo "setup: $venv ready"
