"""The deep-RL baseline (issue #23 item 4): amm.Env plays amm run's test and training
episodes (reset(options={"episode": K})), amm's statistics from Python, and
scripts/maskable_ppo_run.py end to end (docs/PYTHON.md, "The deep-RL baseline")."""

import csv
import json
import os
import subprocess
import sys

import numpy as np
import pytest
import yaml

import amm
from conftest import QUICK, SOURCE_DIR, run_cli

RUNNER = SOURCE_DIR / "scripts" / "maskable_ppo_run.py"
TABLES = SOURCE_DIR / "scripts" / "results_tables.py"
# A small run of the quick scenario: one layout, 30 training / 4 test environments, 12 steps.
SMALL = ["domain_shift.train_environments=30", "domain_shift.test_environments=4", "episode.steps=12",
         "output.early_steps=5", "output.bootstrap_resamples=500"]


def trace(path):
    return list(csv.DictReader(open(path)))


def play_forward(env, k):
    """Test episode k with amm.policies.forward: per-step (x, y, detected)."""
    obs, info = env.reset(options={"episode": k})
    policy = amm.policies.forward(env)
    rows = [(*info["pose"][:2], int(info["detected"]))]
    truncated = False
    while not truncated:
        obs, _, _, truncated, info = env.step(policy(obs, info))
        rows.append((*info["pose"][:2], int(info["detected"])))
    return rows


@pytest.mark.parametrize("layout,k", [("road", 0), ("circular", 3)])
def test_test_episode_is_amm_renders(tmp_path, layout, k):
    # The quick scenario has sensor and odometry noise: the noise streams must match too.
    out = tmp_path / "trace.csv"
    run_cli("render", QUICK, "--layout", layout, "--episode", f"test:{k}", "--method", "forward", "--trace", out,
            "--quiet")
    want = trace(out)
    got = play_forward(amm.Env(QUICK, layout=layout, split="test", method="forward"), k)
    assert len(got) == len(want)
    assert [d for _, _, d in got] == [int(r["detected"]) for r in want]
    np.testing.assert_allclose([(x, y) for x, y, _ in got], [(float(r["x"]), float(r["y"])) for r in want], atol=2e-6)


def test_episode_option():
    env = amm.Env(QUICK, layout="road", split="test")
    _, info = env.reset(options={"episode": 7})
    assert int(info["env"]) == 7 and env.env_index == 7
    a = env.reset(options={"episode": 7})[1]["pose"]
    env.reset(seed=3)  # the seed's stream is separate
    np.testing.assert_array_equal(env.reset(options={"episode": 7})[1]["pose"], a)
    for bad, msg in [({"episode": 10}, "out of range"), ({"episode": -1}, "out of range"),
                     ({"episode": 1.0}, "must be an integer"), ({"episode": 1, "env": 1}, "exclude each other")]:
        with pytest.raises(ValueError, match=msg):
            env.reset(options=bad)
    train = amm.Env(QUICK, layout="road", split="train")
    n = train.split_size
    assert int(train.reset(options={"episode": n + 5})[1]["env"]) == 5
    p0 = train.reset(options={"episode": 5})[1]["pose"]
    p1 = train.reset(options={"episode": n + 5})[1]["pose"]
    assert not np.array_equal(p0, p1)  # the same environment in the next epoch starts elsewhere


def stage_rows(run, layout, seed):
    """The episode rows (split at commas) of an amm run's stage files of one layout and
    replicate: method, episode, poles, detected per step, ..."""
    sys.path.insert(0, str(RUNNER.parent))
    try:
        from maskable_ppo_run import stage_files
    finally:
        sys.path.pop(0)
    return [line.split(",") for path in stage_files(str(run), layout, seed)
            for line in open(path).read().splitlines()[1:] if not line.startswith("model,")]


def stage_pct(run, layout, seed):
    """{method: [per-step detected % of each test episode]} of an amm run's stages."""
    out = {}
    for p in stage_rows(run, layout, seed):
        out.setdefault(p[0], []).append([100.0 * int(d) / int(p[2]) for d in p[3].split()])
    return out


def test_statistics_are_amm_runs(tmp_path):
    # Two replicates: the t interval of curves.csv and the paired bootstrap of comparisons.csv,
    # from the stage files' per-episode values.
    out = tmp_path / "run"
    sets = [x for s in SMALL + ["seeds=2", "layouts=[road]", "methods=[random,forward]"] for x in ("--set", s)]
    run_cli("run", QUICK, "--out", out, "--no-figures", "--quiet", "--threads", "1", *sets)
    stages = {seed: stage_pct(out, "road", seed) for seed in (1, 2)}
    six = lambda values: tuple(f"{v:.6f}" for v in values)  # noqa: E731
    resamples = int(yaml.safe_load(open(out / "scenario.yaml"))["output"]["bootstrap_resamples"])
    intervals = {}
    for m in ("random", "forward"):
        per_seed = []  # per replicate: the curve, step by step
        for seed in (1, 2):
            curve = []
            for t in range(len(stages[seed][m][0])):
                total = 0.0
                for episode in stages[seed][m]:
                    total += episode[t]
                curve.append(total / len(stages[seed][m]))
            per_seed.append(curve)
        intervals[m] = amm.replicate_bootstrap(per_seed, resamples, 1, f"bootstrap-curves/road/{m}")
    for row in csv.DictReader(open(out / "curves.csv")):
        t, m = int(row["step"]), row["method"]
        assert six(intervals[m][t]) == (row["detected_pct"], row["detected_lo"], row["detected_hi"])
    d = [[f[-1] - r[-1] for f, r in zip(stages[s]["forward"], stages[s]["random"])] for s in (1, 2)]
    row = next(c for c in csv.DictReader(open(out / "comparisons.csv"))
               if (c["method"], c["baseline"], c["metric"], c["window"]) == ("forward", "random", "detected", "final"))
    got = amm.paired_bootstrap(d, 500, 1, "bootstrap/road/forward/random/detected/final")
    assert six(got) == (row["diff"], row["lo"], row["hi"])
    with pytest.raises(ValueError, match="empty"):
        amm.paired_bootstrap([[1.0], []], 100, 1, "x")
    with pytest.raises(ValueError, match="not finite"):
        amm.t_interval([1.0, float("nan")])
    # replicate_bootstrap's bad input: ragged replicates, none, a bad resample count, NaN.
    with pytest.raises(ValueError, match=r"values\[1\] has 1 numbers, replicate_bootstrap: values\[0\] 2"):
        amm.replicate_bootstrap([[1.0, 2.0], [1.0]], 100, 1, "x")
    with pytest.raises(ValueError, match="no replicates"):
        amm.replicate_bootstrap([], 100, 1, "x")
    with pytest.raises(ValueError, match="resamples"):
        amm.replicate_bootstrap([[1.0]], 0, 1, "x")
    with pytest.raises(ValueError, match="not finite"):
        amm.replicate_bootstrap([[1.0], [float("inf")]], 100, 1, "x")
    assert amm.replicate_bootstrap([[3.0, 4.0]], 100, 1, "x") == [(3.0, 3.0, 3.0), (4.0, 4.0, 4.0)]  # n = 1


def runner(*args):
    p = subprocess.run([sys.executable, str(RUNNER), *map(str, args)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    return p.stderr


def test_runner_end_to_end(tmp_path):
    if os.environ.get("AMM_REQUIRE_RL") != "1":
        pytest.importorskip("sb3_contrib")
    run = tmp_path / "run"
    sets = [x for s in SMALL + ["layouts=[road]", "methods=[random,lmd_rrt_axis_origin,forward]"] for x in ("--set", s)]
    run_cli("run", QUICK, "--out", run, "--no-figures", "--quiet", "--threads", "1", *sets)

    # The runner with amm's forward policy reproduces amm run's forward: same test episodes,
    # same per-seed curves, the same paired bootstrap.
    fwd = tmp_path / "forward"
    runner("--compare", run, "--out", fwd, "--policy", "forward", "--frame", "forward", "--quiet")
    def detection(path):  # forward's rows of curves_by_seed.csv: seed, layout, method, step, detected_pct
        return [r.split(",")[:5] for r in open(path).read().splitlines()[1:] if r.split(",")[2] == "forward"]

    assert detection(fwd / "curves_by_seed.csv") == detection(run / "curves_by_seed.csv")
    ours = {(c["baseline"], c["window"]): c for c in csv.DictReader(open(fwd / "comparisons.csv"))}
    assert set(ours) == {(b, w) for b in ("random", "lmd_rrt_axis_origin") for w in ("final", "mean", "early")}
    for c in csv.DictReader(open(run / "comparisons.csv")):
        if c["method"] == "forward" and c["metric"] == "detected":
            o = ours[(c["baseline"], c["window"])]
            assert (o["diff"], o["lo"], o["hi"]) == (c["diff"], c["lo"], c["hi"])

    # MaskablePPO at a tiny budget: well-formed outputs that results_tables.py reads.
    ppo = tmp_path / "ppo"
    runner("--compare", run, "--out", ppo, "--budget", "240", "--ppo", "n_steps=120", "--ppo", "batch_size=60",
           "--ppo", "n_epochs=1", "--quiet")
    summary = json.load(open(ppo / "summary.json"))
    assert summary["seeds"] == [1] and summary["budget"] == 240 and summary["torch_threads"] == 1
    (result,) = summary["results"]
    assert result["method"] == "maskable_ppo" and result["train_steps"] == 240 and result["seconds"]["train"] > 0
    assert 0 < result["cpu_seconds"]["train"] and 0 < result["cpu_seconds"]["test_layout"]
    curves = list(csv.DictReader(open(ppo / "curves.csv")))
    assert [int(r["step"]) for r in curves] == list(range(13))
    assert all(0 <= float(r["detected_lo"]) <= float(r["detected_pct"]) <= float(r["detected_hi"]) <= 100 for r in curves)
    episodes = list(csv.DictReader(open(ppo / "episodes.csv")))
    assert len(episodes) == 4 and all(len(e["detected"].split()) == 13 for e in episodes)
    assert [e["poles"] for e in episodes] == [p[2] for p in stage_rows(run, "road", 1) if p[0] == "forward"]
    p = subprocess.run([sys.executable, str(TABLES), str(run), "--extra", str(ppo), "--baseline", "forward"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    method_row, paired_row = [line for line in p.stdout.splitlines() if line.startswith("| road | maskable_ppo | ")]
    assert method_row.endswith("| - | - | - |")  # localization: not measured
    assert "[" in paired_row and paired_row.endswith("| - | - |")  # paired differences: detection only
