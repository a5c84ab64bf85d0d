#!/usr/bin/env python3
"""Paired comparison of the same methods between two `amm run` output folders.

Usage: scripts/compare_runs.py RUN_B RUN_A [--method NAME ...] [--pair B_NAME:A_NAME ...]
                              [--resamples N]

RUN_A and RUN_B are runs of one scenario that differ in a setting (say `--set
nnql.reward=mixed` against the default): the same seeds, so the same test environments,
start poses and noise streams for every method (docs/DESIGN.md, "Randomness"), and each
test episode of RUN_B is paired with the same episode of RUN_A. For every layout and
every method in both runs (or those named by --method), prints B - A with amm's own
two-level paired bootstrap over replicates and episodes (amm.paired_bootstrap,
core/statistics.h; `--resamples` default: RUN_A's output.bootstrap_resamples, seed RUN_A's
base seed, stream compare/<layout>/<method>/<metric>/<window>) for:

- detected % at t = T and its mean over steps 0..T (as comparisons.csv);
- localized % at t = T and its mean over steps 0..T;
- the first localized step (an episode never localized counts as T + 1), mean of A, of B,
  and B - A.

`--pair B_NAME:A_NAME` (repeatable) compares method B_NAME of RUN_B with method A_NAME of
RUN_A on the same episodes instead (say a learned method run with a new setting against
a reference policy that only RUN_A ran); the table's method column then reads
"B_NAME - A_NAME".

Reads only the runs' stage files and summary.json; a pair of runs whose seeds, steps or
episodes' pole counts differ is refused (exit 2). Needs the amm Python module (PYTHONPATH=
build/python, README "Python").
"""

import argparse
import json
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_stages import detected_pct, mean_of, read_stages  # noqa: E402


def fail(message):
    print(f"compare_runs.py: {message}", file=sys.stderr)
    sys.exit(2)


def stages(run, layout, seed):
    try:
        return read_stages(run, layout, seed)
    except SystemExit as e:  # a missing or malformed stage file: bad input, exit 2
        fail(str(e))


def summary(run):
    path = os.path.join(run, "summary.json")
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{path}: {e}")


def resamples_of(run):
    path = os.path.join(run, "scenario.yaml")
    try:
        with open(path) as f:
            m = re.search(r"^  bootstrap_resamples: (\d+)$", f.read(), re.M)
    except OSError as e:
        fail(f"{path}: {e}")
    if not m:
        fail(f"{path}: no output.bootstrap_resamples")
    return int(m.group(1))



def first_localized(e):
    for t, ok in enumerate(e.localized):
        if ok:
            return t
    return len(e.localized)  # T + 1: never


METRICS = [
    ("detected", "final", lambda e: detected_pct(e)[-1]),
    ("detected", "mean", lambda e: mean_of(detected_pct(e))),
    ("localized", "final", lambda e: 100.0 * e.localized[-1]),
    ("localized", "mean", lambda e: 100.0 * mean_of(e.localized)),
    ("first_localized", "step", first_localized),
]


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("run_b")
    p.add_argument("run_a")
    p.add_argument("--method", action="append", default=[])
    p.add_argument("--pair", action="append", default=[], metavar="B_NAME:A_NAME")
    p.add_argument("--resamples", type=int)
    a = p.parse_args(argv[1:])
    import amm

    sa, sb = summary(a.run_a), summary(a.run_b)
    for key in ("seeds", "steps", "test_environments"):
        if sa.get(key) != sb.get(key):
            fail(f"the runs differ in {key}: {sa.get(key)} ({a.run_a}) against {sb.get(key)} ({a.run_b})")
    resamples = a.resamples if a.resamples is not None else resamples_of(a.run_a)
    layouts = list(dict.fromkeys(r["layout"] for r in sa["results"]))
    print(f"B = {a.run_b}, A = {a.run_a}: seeds {sa['seeds'][0]}..{sa['seeds'][-1]}, "
          f"{sa['test_environments']} test episodes per layout and seed; B - A, 95 % paired bootstrap "
          f"({resamples} resamples; * the interval excludes 0).\n")
    print("| layout | method | detected (t=T) | detected (mean) | localized (t=T) | localized (mean) "
          "| first localized step A / B | B - A |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    compared = 0
    for layout in layouts:
        stages_a = {s: stages(a.run_a, layout, s) for s in sa["seeds"]}
        stages_b = {s: stages(a.run_b, layout, s) for s in sa["seeds"]}
        first = sa["seeds"][0]
        methods = [(m, m) for m in stages_a[first] if m in stages_b[first]]
        if a.method:
            methods = [(m, m) for m in a.method if (m, m) in methods]
        if a.pair:
            methods = []
            for pair in a.pair:
                mb, sep, ma = pair.partition(":")
                if not sep or not mb or not ma:
                    fail(f"--pair {pair}: expected B_NAME:A_NAME")
                if mb not in stages_b[first] or ma not in stages_a[first]:
                    fail(f"--pair {pair}: no test stage of {mb} in {a.run_b} or of {ma} in {a.run_a} ({layout})")
                methods.append((mb, ma))
        for method_b, method_a in methods:
            method = method_b if method_b == method_a else f"{method_b} - {method_a}"
            cells, means = [], None
            for metric, window, value in METRICS:
                d, va, vb = [], [], []
                for s in sa["seeds"]:
                    ea, eb = stages_a[s].get(method_a), stages_b[s].get(method_b)
                    if ea is None or eb is None:
                        fail(f"no test stage of {method}, layout {layout}, seed {s} in both runs")
                    if [e.poles for e in ea] != [e.poles for e in eb] or \
                            [len(e.detected) for e in ea] != [len(e.detected) for e in eb]:
                        fail(f"seed {s}, layout {layout}, {method}: the runs' test episodes differ "
                             "(pole counts or steps): not the same scenario and seeds")
                    if metric != "detected" and (any(e.localized is None for e in ea + eb)):
                        fail(f"seed {s}, layout {layout}, {method}: a stage without localized steps")
                    va += [value(e) for e in ea]
                    vb += [value(e) for e in eb]
                    d.append([value(y) - value(x) for x, y in zip(ea, eb)])
                diff, lo, hi = amm.paired_bootstrap(d, resamples, int(sa["seed"]),
                                                    f"compare/{layout}/{method}/{metric}/{window}")
                star = " *" if lo > 0 or hi < 0 else ""
                cell = f"{diff:+.1f} [{lo:+.1f}, {hi:+.1f}]{star}"
                if metric == "first_localized":
                    means = f"{mean_of(va):.1f} / {mean_of(vb):.1f}"
                    cell = f"{diff:+.2f} [{lo:+.2f}, {hi:+.2f}]{star}"
                cells.append(cell)
            print(f"| {layout} | {method} | " + " | ".join(cells[:4]) + f" | {means} | {cells[4]} |")
            compared += 1
    if compared == 0:
        fail("no method is in both runs")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
