#!/usr/bin/env python3
"""The deep-RL baseline of issue #23: MaskablePPO (sb3-contrib) trained and tested like NNQL.

    scripts/maskable_ppo_run.py [SCENARIO] --out DIR [--compare RUN_DIR] [--set KEY=VALUE ...]
                                [--seeds N] [--layout NAME ...] [--budget STEPS] [--ppo KEY=VALUE ...]

For each replicate k (seed = the scenario's seed + k, as `amm run --seeds N`) and layout:

- training: `amm.Env(split="train", obs_mode="flat")` plays NNQL's Q-learning episodes in
  NNQL's order (`reset(options={"episode": i})`, i = 0, 1, ...: training environment
  i mod N from the start pose NNQL's method `--frame` trains from), for the step budget
  NNQL trains with (train_environments x nnql.epochs x episode.steps unless --budget);
- test: test episode K = 0..test_environments-1 exactly as `amm run` tests it
  (`reset(options={"episode": K})`: its environment, start pose and noise streams), the
  policy greedy (deterministic) under the action mask.

Writes into DIR, in `amm run`'s shapes (README, "Outputs of amm run"): curves.csv,
curves_by_seed.csv (localization columns empty: the runner measures detection only),
episodes.csv (seed,layout,method,episode,poles,detected: each test episode's detected
poles per step 0..T, space-separated, as amm's stage files hold them), summary.json
(results as amm's, with the wall times) and, with --compare RUN_DIR (an `amm run` output
folder of the same scenario and seeds), comparisons.csv: the method against every method
of that run, detected % at windows final / mean / early, each with amm's own paired
bootstrap (amm.paired_bootstrap: core/statistics.h, the stream experiment/aggregate.cpp
names) over the run's per-episode values in RUN_DIR/stages/ (one file per layout and
seed, or per layout, seed and method). Then
`scripts/results_tables.py RUN_DIR --extra DIR` shows it beside the run's methods.
Without SCENARIO, --compare's RUN_DIR/scenario.yaml is the scenario. Torch runs on one
thread on the CPU. docs/PYTHON.md, "The deep-RL baseline", has the measured numbers.
"""
import argparse
import csv
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_stages import detected_pct as pct, mean_of, read_stages, stage_files  # noqa: E402  (stage_files: tests import it from here)

METHOD = "maskable_ppo"
# MaskablePPO's settings unless --ppo changes them: SB3's defaults except n_steps and
# batch_size, chosen so that a rollout is 20 episodes of 100 steps and the paper's
# budget (100,000 steps) is exactly 50 rollouts.
PPO_DEFAULTS = {"n_steps": 2000, "batch_size": 100, "n_epochs": 10, "learning_rate": 3e-4, "gamma": 0.99,
                "gae_lambda": 0.95, "ent_coef": 0.0, "clip_range": 0.2}


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scenario", nargs="?", help="scenario YAML (default: RUN_DIR/scenario.yaml of --compare)")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--compare", metavar="RUN_DIR", help="an amm run output folder: paired comparisons against its methods")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="scenario override, as amm --set (repeatable)")
    p.add_argument("--seeds", type=int, help="replicates (default: the scenario's `seeds`)")
    p.add_argument("--layout", dest="layouts", action="append", help="layout name (repeatable; default: all)")
    p.add_argument("--budget", type=int, help="training steps per model (default: NNQL's)")
    p.add_argument("--frame", default="lmd_rrt_axis_origin",
                   help="the method whose episode setup (ICS, hence action frame) and streams the agent uses")
    p.add_argument("--ppo", action="append", default=[], metavar="KEY=VALUE", help="a MaskablePPO keyword (repeatable)")
    p.add_argument("--policy", choices=[METHOD, "forward"], default=METHOD,
                   help="forward: no training, amm.policies.forward tested the same way (with --frame forward its "
                        "outputs must equal amm run's forward: a check of the runner)")
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args(argv)
    if a.scenario is None:
        if a.compare is None:
            p.error("give SCENARIO or --compare RUN_DIR")
        a.scenario = os.path.join(a.compare, "scenario.yaml")
    if a.seeds is not None and a.seeds < 1:
        p.error("--seeds must be at least 1")
    if a.budget is not None and a.budget < 1:
        p.error("--budget must be at least 1")
    a.ppo_kwargs = dict(PPO_DEFAULTS)
    for item in a.ppo:
        key, eq, value = item.partition("=")
        if not eq or key not in PPO_DEFAULTS:
            p.error(f"--ppo {item}: expected KEY=VALUE with KEY one of {sorted(PPO_DEFAULTS)}")
        a.ppo_kwargs[key] = type(PPO_DEFAULTS[key])(value)
    return a


def scenario_values(env):
    """The resolved scenario of an Env as a dict (amm's own YAML)."""
    import yaml

    return yaml.safe_load(env.unwrapped._core.scenario_yaml())


def training_env(amm, gym, scenario, layout, overrides, frame):
    """amm.Env on the train split whose resets play NNQL's training episodes 0, 1, 2, ..."""

    class TrainingEpisodes(gym.Wrapper):
        def __init__(self, env):
            super().__init__(env)
            self.next_episode = 0

        def reset(self, *, seed=None, options=None):
            out = self.env.reset(options={"episode": self.next_episode})
            self.next_episode += 1
            return out

        def action_masks(self):
            return self.env.unwrapped.action_masks()

    return TrainingEpisodes(amm.Env(scenario, layout=layout, split="train", method=frame, obs_mode="flat",
                                    overrides=overrides))


def train(amm, gym, scenario, layout, overrides, frame, seed, budget, ppo_kwargs, label=None):
    from sb3_contrib import MaskablePPO
    from stable_baselines3.common.callbacks import BaseCallback

    class Progress(BaseCallback):
        """One line per rollout on stderr: steps so far and wall time."""

        def _on_step(self):
            return True

        def _on_rollout_end(self):
            print(f"{label}: {self.num_timesteps}/{budget} steps, {time.perf_counter() - t0:.0f} s", file=sys.stderr,
                  flush=True)

    env = training_env(amm, gym, scenario, layout, overrides, frame)
    t0, c0 = time.perf_counter(), time.process_time()
    model = MaskablePPO("MlpPolicy", env, seed=seed, device="cpu", verbose=0, **ppo_kwargs)
    model.learn(total_timesteps=budget, callback=Progress() if label else None)
    return model, time.perf_counter() - t0, time.process_time() - c0, int(model.num_timesteps)


def test(amm, scenario, layout, overrides, frame, model):
    """Each test episode's (poles, detected per step 0..T) under the greedy masked policy
    (model None: amm.policies.forward), the wall and the CPU seconds."""
    env = amm.Env(scenario, layout=layout, split="test", method=frame, obs_mode="flat", overrides=overrides)
    if model is None:
        forward = amm.policies.forward(env)
        act = lambda obs, info: forward(obs, info)  # noqa: E731
    else:
        act = lambda obs, info: model.predict(obs, action_masks=env.action_masks(), deterministic=True)[0]  # noqa: E731
    episodes = []
    t0, c0 = time.perf_counter(), time.process_time()
    for k in range(env.split_size):
        obs, info = env.reset(options={"episode": k})
        detected = [int(info["detected"])]
        truncated = False
        while not truncated:
            obs, _, _, truncated, info = env.step(int(act(obs, info)))
            detected.append(int(info["detected"]))
        episodes.append((int(info["poles"]), detected))
    return episodes, time.perf_counter() - t0, time.process_time() - c0



def mean_over_episodes(curves):
    """Per step, the mean over episodes summed in episode order (as MethodRun::detected_pct(),
    so that the digits amm prints agree)."""
    out = [0.0] * len(curves[0])
    for c in curves:
        for t, v in enumerate(c):
            out[t] += v
    return [v / len(curves) for v in out]



def window_value(episode, window, early_steps):
    """An episode's detected % over a window, as experiment/aggregate.cpp's episode_value()."""
    v = pct(episode)
    if window == "final":
        return v[-1]
    last = min(len(v), early_steps + 1) if window == "early" else len(v)
    return mean_of(v[:last])


def fmt(v):
    return f"{v:.6f}"


def main(argv):
    a = parse_args(argv)
    method = a.policy
    import torch

    torch.set_num_threads(1)
    import gymnasium as gym

    import amm

    scenario = os.path.abspath(a.scenario)
    probe = amm.Env(scenario, overrides=a.sets)
    values = scenario_values(probe)
    base_seed = int(values["seed"])
    seeds = [base_seed + k for k in range(a.seeds if a.seeds is not None else int(values.get("seeds", 1)))]
    layouts = a.layouts or amm.layouts(scenario, overrides=a.sets)
    steps = int(values["episode"]["steps"])
    budget = a.budget or int(values["domain_shift"]["train_environments"]) * int(values["nnql"]["epochs"]) * steps
    output = values.get("output", {}) or {}
    early_steps = int(output.get("early_steps", 0) or 0)
    resamples = int(output.get("bootstrap_resamples", 10000))

    # runs[(seed, layout)] = test episodes; timings per (seed, layout)
    runs, timing = {}, {}
    for seed in seeds:
        overrides = list(a.sets) + [f"seed={seed}", "seeds=1"]
        for layout in layouts:
            if a.policy == METHOD:
                model, train_s, train_cpu, trained = train(amm, gym, scenario, layout, overrides, a.frame, seed,
                                                           budget, a.ppo_kwargs,
                                                           None if a.quiet else f"{layout} seed {seed}")
            else:
                model, train_s, train_cpu, trained = None, 0.0, 0.0, 0
            episodes, test_s, test_cpu = test(amm, scenario, layout, overrides, a.frame, model)
            runs[(seed, layout)] = episodes
            timing[(seed, layout)] = {"train": train_s, "test": test_s, "train_cpu": train_cpu, "test_cpu": test_cpu,
                                      "train_steps": trained}
            if not a.quiet:
                final = np.mean([pct(e)[-1] for e in episodes])
                print(f"{layout} seed {seed}: trained {trained} steps in {train_s:.1f} s, "
                      f"tested {len(episodes)} episodes in {test_s:.1f} s: detected {final:.1f} % at t = {steps}",
                      file=sys.stderr)

    os.makedirs(a.out, exist_ok=True)
    # Per-seed curves: the mean over test episodes per step, as MethodRun::detected_pct().
    by_seed = {k: mean_over_episodes([pct(e) for e in v]) for k, v in runs.items()}
    with open(os.path.join(a.out, "episodes.csv"), "w", newline="") as f:
        f.write("seed,layout,method,episode,poles,detected\n")
        for (seed, layout), episodes in runs.items():
            for k, (poles, detected) in enumerate(episodes):
                f.write(f"{seed},{layout},{method},{k},{poles},{' '.join(map(str, detected))}\n")
    with open(os.path.join(a.out, "curves_by_seed.csv"), "w", newline="") as f:
        f.write("seed,layout,method,step,detected_pct,localization_pct,localized_ever_pct\n")
        for (seed, layout), curve in by_seed.items():
            for t, v in enumerate(curve):
                f.write(f"{seed},{layout},{method},{t},{fmt(v)},,\n")
    results = []
    with open(os.path.join(a.out, "curves.csv"), "w", newline="") as f:
        f.write("layout,method,step,detected_pct,localization_pct,detected_lo,detected_hi,localization_lo,localization_hi\n")
        for layout in layouts:
            curves = [by_seed[(s, layout)] for s in seeds]
            # amm run's curve intervals: one bootstrap of whole replicates per layout and
            # method (experiment/aggregate.cpp), here over each step and the mean over steps.
            iv = amm.replicate_bootstrap([list(c) + [mean_of(c)] for c in curves], resamples, base_seed,
                                         f"bootstrap-curves/{layout}/{method}")
            for t in range(steps + 1):
                m, lo, hi = iv[t]
                f.write(f"{layout},{method},{t},{fmt(m)},,{fmt(lo)},{fmt(hi)},,\n")
            final, mean = iv[steps], iv[steps + 1]
            sec = {k: sum(timing[(s, layout)][k] for s in seeds) for k in ("train", "test", "train_cpu", "test_cpu")}
            row = {"layout": layout, "method": method, "reference": method != METHOD}
            for key, iv in (("detected_pct_final", final), ("detected_pct_mean", mean)):
                row[key], row[key + "_lo"], row[key + "_hi"] = iv
            for key in ("localization_pct_final", "localization_pct_mean", "localized_ever_pct_final"):
                row[key] = row[key + "_lo"] = row[key + "_hi"] = None
            row["train_steps"] = timing[(seeds[0], layout)]["train_steps"]
            row["seconds"] = {"train": round(sec["train"], 3), "test_layout": round(sec["test"], 3)}
            # CPU seconds of this process (time.process_time: every thread, torch's and
            # the simulator's), beside the wall seconds, which a shared machine inflates.
            row["cpu_seconds"] = {"train": round(sec["train_cpu"], 3), "test_layout": round(sec["test_cpu"], 3)}
            results.append(row)

    comparisons = []
    if a.compare:
        windows = ["final", "mean"] + (["early"] if early_steps > 0 else [])
        for layout in layouts:
            stages = {s: read_stages(a.compare, layout, s) for s in seeds}
            # The run's methods in its order (summary.json), each found in every replicate's stages.
            named = [r["method"] for r in json.load(open(os.path.join(a.compare, "summary.json")))["results"]
                     if r["layout"] == layout]
            for baseline in [b for b in named if b != method]:
                for s in seeds:
                    if baseline not in stages[s]:
                        raise SystemExit(f"--compare {a.compare}: no test stage of {baseline}, layout {layout}, seed {s}")
                    theirs, ours = stages[s][baseline], runs[(s, layout)]
                    if [e[0] for e in theirs] != [e[0] for e in ours] or len(theirs[0][1]) != len(ours[0][1]):
                        raise SystemExit(f"--compare {a.compare}: seed {s}, layout {layout}: its test episodes "
                                         "are not this scenario's (pole counts or steps differ)")
                for window in windows:
                    d = [[window_value(o, window, early_steps) - window_value(b, window, early_steps)
                          for o, b in zip(runs[(s, layout)], stages[s][baseline])] for s in seeds]
                    stream = f"bootstrap/{layout}/{method}/{baseline}/detected/{window}"
                    diff, lo, hi = amm.paired_bootstrap(d, resamples, base_seed, stream)
                    comparisons.append({"layout": layout, "method": method, "baseline": baseline,
                                        "metric": "detected", "window": window, "diff": diff, "lo": lo, "hi": hi})
        with open(os.path.join(a.out, "comparisons.csv"), "w", newline="") as f:
            w = csv.writer(f, lineterminator="\n")
            w.writerow(["layout", "method", "baseline", "metric", "window", "diff", "lo", "hi"])
            for c in comparisons:
                w.writerow([c["layout"], c["method"], c["baseline"], c["metric"], c["window"],
                            fmt(c["diff"]), fmt(c["lo"]), fmt(c["hi"])])

    summary = {"scenario": values.get("name", ""), "seed": base_seed, "seeds": seeds, "steps": steps,
               "train_environments": int(values["domain_shift"]["train_environments"]),
               "test_environments": int(values["domain_shift"]["test_environments"]), "confidence": 0.95,
               "method": method, "frame": a.frame, "budget": budget, "ppo": a.ppo_kwargs,
               "torch": torch.__version__, "torch_threads": torch.get_num_threads(),
               "results": results, "comparisons": comparisons,
               "runs": [{"seed": s, "layout": l, **{k: (round(v, 3) if isinstance(v, float) else v)
                                                     for k, v in timing[(s, l)].items()}} for s, l in timing]}
    with open(os.path.join(a.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
        f.write("\n")
    if not a.quiet:
        print(f"wrote {a.out}/{{curves.csv,curves_by_seed.csv,episodes.csv,summary.json"
              f"{',comparisons.csv' if a.compare else ''}}}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
