"""Reads the test stages of an `amm run` output folder (experiment/stages.cpp): the
per-episode record the run's curves and comparisons are computed from. Shared by
scripts/maskable_ppo_run.py and scripts/compare_runs.py."""

import collections
import glob
import os

# One test episode of a stage file: the poles of its environment, the poles detected so
# far at each step 0..T, and 1/0 per step for localized (None when the line has none).
Episode = collections.namedtuple("Episode", "poles detected localized")


def mean_of(v):
    """The mean summed in order (core/statistics.h, mean_of), so printed digits agree with amm's."""
    total = 0.0
    for x in v:
        total += x
    return total / len(v)


def detected_pct(episode):
    """An episode's detected % per step (an Episode, or any (poles, detected, ...) tuple)."""
    poles, detected = episode[0], episode[1]
    return [100.0 * d / poles if poles else 0.0 for d in detected]


def stage_files(run_dir, layout, seed):
    """The stage files of one layout and replicate of an amm run (experiment/stages.cpp):
    one for every method (stages/<layout>__seed<S>.test.csv, v3) or one per method
    (stages/<layout>__seed<S>__<method>.test.csv, v4)."""
    folder = os.path.join(run_dir, "stages")
    both = os.path.join(folder, f"{layout}__seed{seed}.test.csv")
    each = sorted(glob.glob(os.path.join(glob.escape(folder), glob.escape(f"{layout}__seed{seed}__") + "*.test.csv")))
    return ([both] if os.path.exists(both) else []) + each


def read_stages(run_dir, layout, seed):
    """{method: [Episode, ...]} of one layout and replicate of an amm run, in episode order.
    SystemExit (with the file named) for a folder without stages or a line out of order."""
    out = {}
    paths = stage_files(run_dir, layout, seed)
    if not paths:
        raise SystemExit(f"{run_dir}: no stage file of layout {layout}, seed {seed} in {run_dir}/stages")
    for path in paths:
        with open(path) as f:
            if not f.readline().startswith("# amm test stage"):
                raise SystemExit(f"{path}: not an amm stage file")
            for number, line in enumerate(f, start=2):
                parts = line.rstrip("\n").split(",")
                if parts[0] == "model":
                    continue
                try:
                    method, e, poles = parts[0], int(parts[1]), int(parts[2])
                    detected = [int(x) for x in parts[3].split()]
                    localized = [int(c) for c in parts[4]] if len(parts) > 4 and parts[4] else None
                except (IndexError, ValueError):
                    raise SystemExit(f"{path}:{number}: not a stage line")
                if localized is not None and (len(localized) != len(detected) or set(localized) - {0, 1}):
                    raise SystemExit(f"{path}:{number}: the localized steps do not match the detected ones")
                episodes = out.setdefault(method, [])
                if e != len(episodes):
                    raise SystemExit(f"{path}:{number}: episodes of {method} out of order")
                episodes.append(Episode(poles, detected, localized))
    return out
