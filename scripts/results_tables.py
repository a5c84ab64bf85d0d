#!/usr/bin/env python3
"""Markdown tables for docs/RESULTS.md from an `amm run` output folder.

Usage: scripts/results_tables.py OUT_DIR [--baseline random]

Prints, per layout, every method's detected and localized % at t=T and their means over
steps, each with its 95 % interval (summary.json), then the paired differences against
the baseline from comparisons.csv, marking with * those whose interval excludes 0.
Only reads what `amm run` wrote; computes nothing new.
"""
import csv
import json
import sys


def fmt(mean, lo, hi):
    if lo == hi:
        return f"{mean:.1f}"
    return f"{mean:.1f} [{lo:.1f}, {hi:.1f}]"


def main(argv):
    if len(argv) < 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    out = argv[1]
    baseline = argv[argv.index("--baseline") + 1] if "--baseline" in argv else "random"
    summary = json.load(open(f"{out}/summary.json"))
    seeds = summary["seeds"]
    print(f"Seeds {seeds[0]}..{seeds[-1]} ({len(seeds)} replicates), "
          f"{summary['train_environments']} training / {summary['test_environments']} test environments, "
          f"{summary['steps']} steps.\n")
    print("| layout | method | detected % (t=T) | detected % (mean) | localized % (t=T) | localized % (mean) | localized ever % (t=T) |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for r in summary["results"]:
        name = r["method"] + (" (reference)" if r.get("reference") else "")
        cells = [fmt(r[k], r[k + "_lo"], r[k + "_hi"]) for k in
                 ("detected_pct_final", "detected_pct_mean", "localization_pct_final",
                  "localization_pct_mean", "localized_ever_pct_final")]
        print(f"| {r['layout']} | {name} | " + " | ".join(cells) + " |")
    print()
    print(f"Paired differences against `{baseline}` (points; 95 % bootstrap interval; * the interval excludes 0):\n")
    print("| layout | method | detected (t=T) | detected (mean) | localized (t=T) | localized (mean) |")
    print("|---|---|---:|---:|---:|---:|")
    rows = {}
    for c in csv.DictReader(open(f"{out}/comparisons.csv")):
        if c["baseline"] != baseline:
            continue
        rows.setdefault((c["layout"], c["method"]), {})[(c["metric"], c["window"])] = c
    for (layout, method), cs in rows.items():
        cells = []
        for key in (("detected", "final"), ("detected", "mean"), ("localization", "final"), ("localization", "mean")):
            c = cs[key]
            d, lo, hi = float(c["diff"]), float(c["lo"]), float(c["hi"])
            cells.append(f"{d:+.1f} [{lo:+.1f}, {hi:+.1f}]" + (" *" if lo > 0 or hi < 0 else ""))
        print(f"| {layout} | {method} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
