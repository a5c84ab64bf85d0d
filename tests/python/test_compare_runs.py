"""scripts/compare_runs.py pairs each test episode of one run with the same episode of
another run of the same scenario and seeds, and refuses runs that are not comparable."""

import subprocess
import sys

import numpy as np
import pytest

from conftest import QUICK, SOURCE_DIR, run_cli

SCRIPT = SOURCE_DIR / "scripts" / "compare_runs.py"
SMALL = ["--set", "layouts=[road]", "--set", "domain_shift.train_environments=20",
         "--set", "domain_shift.test_environments=6", "--set", "episode.steps=20",
         "--set", "methods=[random,lmd_rrt_axis_origin]", "--no-figures", "--quiet"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("compare")
    out = {}
    for name, extra in (("a", []), ("b", ["--set", "nnql.reward=mixed", "--set", "nnql.localization_weight=5"]),
                        ("other_seeds", ["--set", "seed=9"])):
        out[name] = root / name
        run_cli("run", QUICK, "--seeds", "2", *SMALL, *extra, "--out", out[name])
    return out


def compare(*args):
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], capture_output=True, text=True, timeout=120)


def rows(stdout):
    """{(layout, method): [cells]} of the printed table."""
    out = {}
    for line in stdout.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) == 8 and cells[0] in ("road",):
            out[(cells[0], cells[1])] = cells[2:]
    return out


def final_detected(run, method):
    """Per replicate, each episode's detected % at t = T, read straight from the stage lines."""
    out = []
    for seed in (1, 2):
        path = run / "stages" / f"road__seed{seed}__{method}.test.csv"
        episodes = []
        for line in path.read_text().splitlines()[1:]:
            parts = line.split(",")
            if parts[0] == method:
                episodes.append(100.0 * int(parts[3].split()[-1]) / int(parts[2]))
        out.append(episodes)
    return np.array(out)


def test_a_run_against_itself_differs_by_nothing(runs):
    p = compare(runs["a"], runs["a"])
    assert p.returncode == 0, p.stderr
    table = rows(p.stdout)
    assert set(table) == {("road", "random"), ("road", "lmd_rrt_axis_origin")}
    for cells in table.values():
        for c in cells[:4] + cells[5:]:
            assert c.startswith("+0.0") and "[+0.0" in c and "*" not in c, cells


def test_the_differences_are_episode_by_episode(runs):
    p = compare(runs["b"], runs["a"])
    assert p.returncode == 0, p.stderr
    table = rows(p.stdout)
    # random has no model: the reward cannot change it, its episodes are the same.
    assert table[("road", "random")][0].startswith("+0.0 [+0.0, +0.0]")
    # The learned method's mean difference is the mean of the paired episode differences.
    d = final_detected(runs["b"], "lmd_rrt_axis_origin") - final_detected(runs["a"], "lmd_rrt_axis_origin")
    printed = float(table[("road", "lmd_rrt_axis_origin")][0].split()[0])
    assert printed == pytest.approx(d.mean(), abs=0.051)
    assert np.abs(d).max() > 0, "the reward changed nothing: the test would not see a wrong pairing"
    only = compare(runs["b"], runs["a"], "--method", "random")
    assert set(rows(only.stdout)) == {("road", "random")}


def test_a_pair_compares_two_methods_on_the_same_episodes(runs):
    p = compare(runs["b"], runs["a"], "--pair", "lmd_rrt_axis_origin:random")
    assert p.returncode == 0, p.stderr
    table = rows(p.stdout)
    assert set(table) == {("road", "lmd_rrt_axis_origin - random")}
    d = final_detected(runs["b"], "lmd_rrt_axis_origin") - final_detected(runs["a"], "random")
    printed = float(table[("road", "lmd_rrt_axis_origin - random")][0].split()[0])
    assert printed == pytest.approx(d.mean(), abs=0.051)
    for bad in ("lmd_rrt_axis_origin", "forward:random", ":random"):
        q = compare(runs["b"], runs["a"], "--pair", bad)
        assert q.returncode == 2 and "--pair" in q.stderr, (bad, q.stderr)


def test_runs_of_other_seeds_are_refused(runs):
    p = compare(runs["other_seeds"], runs["a"])
    assert p.returncode == 2 and "differ in seeds" in p.stderr, p.stderr
    p = compare(runs["a"], runs["a"].parent / "missing")
    assert p.returncode == 2 and "summary.json" in p.stderr


def test_a_malformed_stage_line_is_named_with_its_file_and_line(runs, tmp_path):
    import shutil
    broken = tmp_path / "broken"
    shutil.copytree(runs["a"], broken)
    stage = broken / "stages" / "road__seed2__random.test.csv"
    lines = stage.read_text().splitlines(keepends=True)
    lines[3] = "random,2,notanumber\n"
    stage.write_text("".join(lines))
    p = compare(broken, runs["a"])
    assert p.returncode == 2, (p.returncode, p.stderr)
    assert f"{stage}:4: not a stage line" in p.stderr
