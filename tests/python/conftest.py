"""Shared helpers of the Python suite: the `amm` program and the repository's files.

ctest runs this suite with PYTHONPATH=build/python, AMM_BIN (the built `amm` program)
and AMM_SOURCE_DIR set (python/CMakeLists.txt). Run by hand:
    PYTHONPATH=build/python python3 -m pytest tests/python
"""

import csv
import io
import os
import pathlib
import subprocess

import numpy as np
import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("AMM_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
QUICK = str(SOURCE_DIR / "scenarios" / "quick.yaml")


def amm_bin():
    path = os.environ.get("AMM_BIN", str(SOURCE_DIR / "build" / "amm"))
    if not os.path.exists(path):
        pytest.fail(f"the amm program is not at {path}: build it (scripts/build.sh) or set AMM_BIN")
    return path


def run_cli(*args, check=True):
    """Runs `amm ARGS...`; returns (exit code, stdout, stderr)."""
    p = subprocess.run([amm_bin(), *map(str, args)], capture_output=True, text=True, timeout=300)
    if check and p.returncode != 0:
        raise AssertionError(f"amm {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
    return p.returncode, p.stdout, p.stderr


def cli_csv(*args):
    """The CSV `amm ARGS...` prints, as a dict of column name -> NumPy array."""
    _, out, _ = run_cli(*args)
    rows = list(csv.reader(io.StringIO(out)))
    header, body = rows[0], rows[1:]
    cols = {}
    for i, name in enumerate(header):
        cols[name] = np.array([float(r[i]) for r in body], dtype=np.float64)
    return cols


def cli_error(*args):
    """The one-line error message of a failing `amm ARGS...` (without "amm: ")."""
    rc, _, err = run_cli(*args, check=False)
    assert rc == 2, (rc, err)
    line = err.strip().splitlines()[-1]
    assert line.startswith("amm: "), line
    return line[len("amm: "):]


@pytest.fixture(scope="session")
def quick():
    return QUICK
