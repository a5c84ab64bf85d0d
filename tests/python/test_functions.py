"""amm.poles, amm.scan and amm.localize equal the `amm` subcommands they wrap."""

import pathlib

import numpy as np
import pytest

import amm
from conftest import QUICK, cli_csv, cli_error


@pytest.mark.parametrize("env,layout", [("test:3", "circular"), ("train:7", "road"), ("source:2", "rectangular"),
                                        ("prototype", "road")])
def test_poles_equals_cli(env, layout):
    cli = cli_csv("poles", QUICK, "--env", env, "--layout", layout)
    xy = amm.poles(QUICK, env=env, layout=layout)
    assert xy.dtype == np.float64 and xy.shape == (len(cli["pole"]), 2)
    np.testing.assert_array_equal(np.round(xy, 6), np.stack([cli["x"], cli["y"]], axis=1))


def test_poles_defaults_and_layout_index():
    # scenario None is the built-in quick scenario; layout 1 is its second layout (road).
    np.testing.assert_array_equal(amm.poles(None, env="test:3", layout=1), amm.poles(QUICK, "test:3", "road"))
    np.testing.assert_array_equal(amm.poles(QUICK), amm.poles(QUICK, env="test:3", layout="circular"))
    assert amm.layouts(QUICK) == ["circular", "road", "rectangular"]
    np.testing.assert_array_equal(amm.poles(pathlib.Path(QUICK)), amm.poles(QUICK))  # os.PathLike works too
    # overrides are `amm --set`'s
    setting = "layouts.0.count=30"
    cli = cli_csv("poles", QUICK, "--env", "prototype", "--set", setting)
    xy = amm.poles(QUICK, env="prototype", overrides=[setting])
    assert len(xy) == len(cli["pole"])
    np.testing.assert_array_equal(np.round(xy, 6), np.stack([cli["x"], cli["y"]], axis=1))


@pytest.mark.parametrize("env,pose,layout", [("test:3", (505.0, 462.0, 30.0), "circular"),
                                             ("train:0", (100.0, 503.0, -90.0), "road")])
def test_scan_equals_cli(env, pose, layout):
    text = ",".join(repr(v) for v in pose)
    cli = cli_csv("scan", QUICK, "--env", env, "--pose", text, "--layout", layout)
    s = amm.scan(QUICK, env, pose, layout=layout)
    assert set(s) >= {"ray", "angle_deg", "range", "hit_x", "hit_y", "pole"}
    assert s["pole"].dtype == np.int32 and s["range"].dtype == np.float64
    for col in ("ray", "pole"):
        np.testing.assert_array_equal(s[col], cli[col].astype(np.int64))
    for col in ("angle_deg", "range", "hit_x", "hit_y"):
        np.testing.assert_array_equal(np.round(s[col], 6), cli[col])
    assert (s["pole"] >= 0).any(), "the pose should see a pole"


def write_csv(path, xy):
    path.write_text("x,y\n" + "".join(f"{x!r},{y!r}\n" for x, y in xy))


def local_map(seed=3):
    """Poles of test environment 3 near a point, moved into a local frame."""
    world = amm.poles(QUICK, "source:3")
    centre = world[7]
    near = world[np.linalg.norm(world - centre, axis=1) < 25]
    th = np.deg2rad(40.0)
    rot = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    rng = np.random.default_rng(seed)
    return world, (near - centre) @ rot.T + rng.normal(0, 0.03, near.shape)


@pytest.mark.parametrize("top", [1, 5, 12])
def test_localize_equals_cli(tmp_path, top):
    world, local = local_map()
    write_csv(tmp_path / "map.csv", world)
    write_csv(tmp_path / "local.csv", local)
    cli = cli_csv("localize", "--map", tmp_path / "map.csv", "--local", tmp_path / "local.csv", "--top", top)
    hyps = amm.localize(world, local, top=top)
    assert hyps.dtype == np.float64 and hyps.shape == (len(cli["rank"]), 4)
    assert 1 <= len(hyps) <= top
    expect = np.stack([cli["x"], cli["y"], cli["theta_deg"], cli["score"]], axis=1)
    np.testing.assert_array_equal(np.round(hyps, 6), expect)


def test_localize_finds_the_pose_and_depends_on_the_seed():
    world, local = local_map()
    best = amm.localize(world, local, top=1)[0]
    # The local frame's origin is pole 7 of the map, rotated by -40 degrees.
    assert np.hypot(*(best[:2] - world[7])) < 0.5
    assert abs(((best[2] + 40.0) + 180) % 360 - 180) < 2.0
    assert amm.localize(world, local, seed=amm.LOCALIZE_CLI_SEED).tobytes() == amm.localize(world, local).tobytes()
    assert amm.localize(world, local[:1]).shape == (0, 4), "fewer than two landmarks: no hypothesis"


def test_errors_are_value_errors_with_the_cli_message(tmp_path):
    cases = [
        (lambda: amm.poles(QUICK, env="test:99"), ("poles", QUICK, "--env", "test:99")),
        (lambda: amm.poles(QUICK, env="bogus"), ("poles", QUICK, "--env", "bogus")),
        (lambda: amm.poles(QUICK, env="test:1", layout="nowhere"),
         ("poles", QUICK, "--env", "test:1", "--layout", "nowhere")),
        (lambda: amm.poles(str(tmp_path / "missing.yaml")), ("poles", tmp_path / "missing.yaml", "--env", "test:3")),
    ]
    for call, args in cases:
        with pytest.raises(ValueError) as e:
            call()
        assert str(e.value) == cli_error(*args)
    world, local = local_map()
    # (`amm localize --top 0` is refused by the argument parser before this check.)
    with pytest.raises(ValueError, match=r"--top must be in \[1, 1000\] \(got 0\)"):
        amm.localize(world, local, top=0)
    with pytest.raises(ValueError, match="shape"):
        amm.localize(world[:, 0], local)
    with pytest.raises(ValueError, match="layout"):
        amm.poles(QUICK, layout=7)


def test_scan_inside_a_pole_is_an_error():
    x, y = amm.poles(QUICK, "test:3")[0]
    with pytest.raises(ValueError, match="inside pole") as e:
        amm.scan(QUICK, "test:3", (x, y, 0.0))
    assert str(e.value) == cli_error("scan", QUICK, "--env", "test:3", "--pose", f"{x!r},{y!r},0")
