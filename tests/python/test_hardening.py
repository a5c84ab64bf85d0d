"""Bad input to the Python module is a ValueError with a message that names it (issue
#26); each case here passed, or raised another error, before the fix."""

import os

import numpy as np
import pytest

import amm
from conftest import QUICK, cli_error


def test_step_refuses_a_float_array_instead_of_truncating_it():
    env = amm.Env()
    env.reset(seed=1)
    for bad in (np.array([7.7]), np.array([7]), 7.7, float("nan"), np.float32(7)):
        with pytest.raises(ValueError, match="action must be an integer"):
            env.step(bad)
    assert env.reset(seed=1)[1]["step"] == 0 and env.step(7)[4]["step"] == 1


def test_reset_refuses_seeds_outside_uint64():
    env = amm.Env()
    for bad in (2**64, 2**64 + 5, -1, -(2**70), 1.0, True, "1", np.float64(3)):
        with pytest.raises(ValueError, match="seed"):
            env.reset(seed=bad)
    # The largest seed works and differs from seed 0 (2**64 used to wrap to 0).
    a, b = env.reset(seed=2**64 - 1), env.reset(seed=0)
    assert not np.array_equal(a[0]["ranges"], b[0]["ranges"]) or a[1]["env"] != b[1]["env"]
    env.reset(seed=np.uint64(2**64 - 1))


def test_localize_refuses_coordinates_the_cli_refuses(tmp_path):
    world = amm.poles(QUICK, "source:3")
    local = world[:5] - world[0]
    # The CLI's CSV reader: |v| <= 1e5 m.
    (tmp_path / "far.csv").write_text("x,y\n0,0\n1e6,3\n")
    (tmp_path / "local.csv").write_text("x,y\n" + "".join(f"{x},{y}\n" for x, y in local))
    assert "out of range (|v| <= 100000 m" in cli_error("localize", "--map", tmp_path / "far.csv",
                                                         "--local", tmp_path / "local.csv")
    far = np.array([[0.0, 0.0], [1e6, 3.0]])
    with pytest.raises(ValueError, match=r"map_xy\[1, 0\] \(x\) = 1000000 is out of range \(\|v\| <= 100000 m"):
        amm.localize(far, local)
    with pytest.raises(ValueError, match=r"local_xy\[0, 1\] \(y\) = 1e\+308 is out of range"):
        amm.localize(world, [[0.0, 1e308], [1.0, 2.0]])  # finite: not "non-finite"
    for bad in (np.nan, np.inf, -np.inf):
        with pytest.raises(ValueError, match=r"local_xy\[1, 0\] \(x\) is not a finite number"):
            amm.localize(world, [[0.0, 0.0], [bad, 2.0]])


def test_shape_errors_name_the_shape():
    world = amm.poles(QUICK, "source:3")
    with pytest.raises(ValueError, match=r"map_xy: expected an array of shape \[n, 2\] \(x, y\), got shape \(5, 3\)"):
        amm.localize(np.zeros((5, 3)), world)
    with pytest.raises(ValueError, match=r"local_xy: .* got shape \(4,\)"):
        amm.localize(world, np.zeros(4))
    with pytest.raises(ValueError, match=r"pose: expected \(x, y, theta_deg\), three numbers, got shape \(2,\)"):
        amm.scan(QUICK, "test:3", (1.0, 2.0))


def test_scan_refuses_non_finite_poses_like_the_cli():
    for i, name in enumerate(("x", "y", "theta_deg")):
        for bad in (np.nan, np.inf):
            pose = [505.0, 462.0, 30.0]
            pose[i] = bad
            with pytest.raises(ValueError, match=f"pose: {name} is not a finite number"):
                amm.scan(QUICK, "test:3", pose)
    assert "--pose: expected X,Y,THETA_DEG" in cli_error("scan", QUICK, "--env", "test:3", "--pose", "nan,462,30")


def test_wrong_types_are_value_errors_not_type_errors():
    world = amm.poles(QUICK, "source:3")
    cases = [
        (lambda: amm.poles(QUICK, env=3), "env: expected a str"),
        (lambda: amm.poles(3), "scenario: expected a path"),
        (lambda: amm.poles(QUICK, layout=1.0), "layout: expected a name or an index"),
        (lambda: amm.poles(QUICK, layout=True), "layout: expected a name or an index"),
        (lambda: amm.poles(QUICK, overrides=[3]), "overrides: expected a str"),
        (lambda: amm.poles(QUICK, overrides=3), "overrides: expected a list"),
        (lambda: amm.scan(QUICK, "test:3", "abc"), "pose: expected"),
        (lambda: amm.scan(QUICK, "test:3", None), "pose: expected"),
        (lambda: amm.localize("map", world), "map_xy: expected an array of numbers"),
        (lambda: amm.localize([[object(), 1]], world), "map_xy: expected an array of numbers"),
        (lambda: amm.localize(world, world, top="5"), "top: expected an integer"),
        (lambda: amm.localize(world, world, top=2.5), "top: expected an integer"),
        (lambda: amm.localize(world, world, seed=-1), r"seed: -1 is out of range \[0, 2\*\*64\)"),
        (lambda: amm.localize(world, world, seed=2**64), "seed: .* is out of range"),
        (lambda: amm.layouts(QUICK, overrides=None), "overrides: expected a list"),
        (lambda: amm.Env(method=3), "method: expected a str"),
        (lambda: amm.Env(split=None), "split: expected a str"),
        (lambda: amm.Env(render_mode="rgb_array", render_size=200.5), "render_size: expected an integer"),
        (lambda: amm.Env(obs_mode="image"), "obs_mode: expected one of"),
        (lambda: amm.Env(landmarks=True), "landmarks: expected one of"),
        (lambda: amm.Env(obs_mode="flat", landmarks="sequence"), "no fixed size"),
        (lambda: amm.Env(landmarks="padded", max_landmarks=0), "max_landmarks: expected an integer"),
    ]
    for call, message in cases:
        with pytest.raises(ValueError, match=message):
            call()
    with pytest.raises(ValueError, match=r"--top must be in \[1, 1000\] \(got 1001\)"):
        amm.localize(world, world, top=1001)
    with pytest.raises(ValueError, match=r"--top must be in \[1, 1000\] \(got 100000000000000000000\)"):
        amm.localize(world, world, top=10**20)


def test_nul_bytes_in_paths_are_refused(tmp_path):
    with pytest.raises(ValueError, match="scenario: contains a NUL byte"):
        amm.Env(QUICK + "\0x")
    with pytest.raises(ValueError, match="scenario: contains a NUL byte"):
        amm.poles(QUICK + "\0x")
    with pytest.raises(ValueError, match="scenario: contains a NUL byte"):
        amm.layouts(QUICK + "\0.yaml")
    with pytest.raises(ValueError, match="NUL byte"):
        amm.Env(QUICK).attach_model(str(tmp_path / "m.ammmodel") + "\0x")
    with pytest.raises(ValueError, match="overrides: contains a NUL byte"):
        amm.poles(QUICK, overrides=["episode.steps=5\0"])


def test_what_the_argument_fuzzer_found_is_a_value_error(tmp_path):
    # tests/fuzz/python_args_fuzz.py found these raising TypeError / RuntimeError.
    env = amm.Env(overrides=["episode.steps=3"])
    for options in [3, "env", [("env", 1)], amm]:
        with pytest.raises(ValueError, match="reset: options must be a dict or None"):
            env.reset(seed=0, options=options)
    with pytest.raises(ValueError, match=r"reset: unknown option\(s\)"):
        env.reset(seed=0, options={1: 2, "x": 3})  # keys of two types: listed, not sorted as values
    for key in ["env", "episode"]:
        for value in [2**63, -(2**63) - 1, 10**20]:
            with pytest.raises(ValueError, match=f'options\\["{key}"\\] = {value} is out of range'):
                env.reset(seed=0, options={key: value})
    # A file name that is not UTF-8 (bytes, or str with surrogate escapes) is a file name.
    for name in [b"\xea\xea.yaml", "\udcea\udcea.yaml"]:
        with pytest.raises(ValueError, match=r"^\\xea\\xea\.yaml: cannot read: No such file"):
            amm.layouts(name)  # the message keeps the name's bytes as escapes
    # The same file name given as bytes is found and read.
    raw = os.fsencode(str(tmp_path)) + b"/\xea.yaml"
    with open(raw, "wb") as f:
        f.write(open(QUICK, "rb").read())
    assert amm.layouts(raw) == amm.layouts(QUICK)
    assert amm.layouts(os.fsdecode(raw)) == amm.layouts(QUICK)
    # Text that has no UTF-8 encoding (a lone surrogate) is refused, not a RuntimeError.
    with pytest.raises(ValueError, match="env: not valid text"):
        amm.poles(QUICK, env="test:\udcea")
