#!/usr/bin/env bash
# `pip install .` as a user does it (docs/PYTHON.md, "pip install"): a fresh venv of the
# python3 on PATH (or $PYTHON), `pip install .` (scikit-build-core builds the extension
# and the `amm` program in build-pip/), then the installed package and program are used
# from outside the source tree. CI runs this after the test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
src=$PWD
py=${PYTHON:-python3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$py" -m venv "$tmp/venv"
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$src}  # reuse build/'s objects (same relative paths)
"$tmp/venv/bin/python" -m pip install -q --disable-pip-version-check "$src"
cd "$tmp"
"$tmp/venv/bin/python" - <<'PY'
import amm, numpy as np
assert amm.__file__.startswith(__import__("sys").prefix), amm.__file__
env = amm.Env(layout="road", obs_mode="flat")
obs, info = env.reset(seed=0)
obs, reward, terminated, truncated, info = env.step(int(np.flatnonzero(info["action_mask"])[0]))
assert obs.dtype == np.float32 and info["step"] == 1 and info["executable"]
print(f"pip_check: amm {amm.__file__} steps (NumPy {np.__version__})")
PY
"$tmp/venv/bin/amm" validate "$src/scenarios/quick.yaml"
echo "pip_check: ok"
