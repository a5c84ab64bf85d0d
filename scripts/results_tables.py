#!/usr/bin/env python3
"""Markdown tables for docs/RESULTS.md from an `amm run` output folder.

Usage: scripts/results_tables.py OUT_DIR [--baseline random] [--quality] [--extra DIR ...]

Prints, per layout, every method's detected and localized % at t=T and their means over
steps, each with its 95 % interval (summary.json; "n = 1, no interval" for one seed), then the paired differences against
the baseline from comparisons.csv, marking with * those whose interval excludes 0.
With --quality, also the localization quality of summary.json (docs/LOCALIZATION.md,
"Metrics"): position error of localized steps, first localization, losses, held at t+10,
own-pose error at t=T. --extra DIR (repeatable) adds the methods of another runner's
folder in the same shapes (summary.json results, comparisons.csv against OUT_DIR's
methods: scripts/maskable_ppo_run.py --compare OUT_DIR); what it does not measure shows
as "-". Only reads what the runs wrote; computes nothing new.
"""
import csv
import json
import sys


def fmt(mean, lo, hi, replicates):
    # As amm's own table: one replicate has no spread to estimate, so no interval (its
    # lo = hi = mean in the files; the heading says "n = 1, no interval"); otherwise the
    # 95 % bootstrap interval over replicates that amm wrote (docs/DESIGN.md,
    # "Statistics"), within [0, 100]. "-" where nothing was measured (--extra).
    if mean is None:
        return "-"
    if replicates < 2 or lo == hi:
        return f"{mean:.1f}"
    return f"{mean:.1f} [{lo:.1f}, {hi:.1f}]"


def main(argv):
    if len(argv) < 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    out = argv[1]
    baseline = argv[argv.index("--baseline") + 1] if "--baseline" in argv else "random"
    summary = json.load(open(f"{out}/summary.json"))
    extras = [argv[i + 1] for i, a in enumerate(argv[:-1]) if a == "--extra"]
    for extra in extras:
        summary["results"] += json.load(open(f"{extra}/summary.json"))["results"]
    seeds = summary["seeds"]
    replicates = f"{len(seeds)} replicates" if len(seeds) > 1 else "1 replicate: n = 1, no interval"
    print(f"Seeds {seeds[0]}..{seeds[-1]} ({replicates}), "
          f"{summary['train_environments']} training / {summary['test_environments']} test environments, "
          f"{summary['steps']} steps.\n")
    print("| layout | method | detected % (t=T) | detected % (mean) | localized % (t=T) | localized % (mean) | localized ever % (t=T) |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for r in summary["results"]:
        name = r["method"] + (" (reference)" if r.get("reference") else "")
        cells = [fmt(r[k], r[k + "_lo"], r[k + "_hi"], len(seeds)) for k in
                 ("detected_pct_final", "detected_pct_mean", "localization_pct_final",
                  "localization_pct_mean", "localized_ever_pct_final")]
        print(f"| {r['layout']} | {name} | " + " | ".join(cells) + " |")
    print()
    over = "over replicates and episodes" if len(seeds) > 1 else "over episodes only: one seed, no training noise"
    print(f"Paired differences against `{baseline}` (points; 95 % bootstrap interval {over}; * the interval excludes 0):\n")
    print("| layout | method | detected (t=T) | detected (mean) | localized (t=T) | localized (mean) |")
    print("|---|---|---:|---:|---:|---:|")
    rows = {}
    comparisons = [c for d in [out] + extras for c in csv.DictReader(open(f"{d}/comparisons.csv"))]
    for c in comparisons:
        if c["baseline"] != baseline:
            continue
        rows.setdefault((c["layout"], c["method"]), {})[(c["metric"], c["window"])] = c
    for (layout, method), cs in sorted(rows.items(), key=lambda kv: [r["layout"] for r in summary["results"]].index(kv[0][0])):
        cells = []
        for key in (("detected", "final"), ("detected", "mean"), ("localization", "final"), ("localization", "mean")):
            c = cs.get(key)
            if c is None:
                cells.append("-")
                continue
            d, lo, hi = float(c["diff"]), float(c["lo"]), float(c["hi"])
            cells.append(f"{d:+.1f} [{lo:+.1f}, {hi:+.1f}]" + (" *" if lo > 0 or hi < 0 else ""))
        print(f"| {layout} | {method} | " + " | ".join(cells) + " |")
    if "--quality" in argv:
        print()
        print("Localization quality, pooled over replicates and test episodes (median / 95th percentile):\n")
        print("| layout | method | position error of localized steps [m] | heading error [deg] | first localized step | never localized % | losses / episode | held at t+10 % | own-pose error at t=T [m] |")
        print("|---|---|---:|---:|---:|---:|---:|---:|---:|")

        def num(v, digits=2):
            return "-" if v is None else f"{v:.{digits}f}"

        for r in summary["results"]:
            q = r.get("localization_quality", {})
            print(f"| {r['layout']} | {r['method']} | {num(q.get('error_median_m'))} / {num(q.get('error_p95_m'))} | "
                  f"{num(q.get('heading_median_deg'))} / {num(q.get('heading_p95_deg'))} | "
                  f"{num(q.get('first_localized_step_mean'), 1)} | {num(q.get('never_localized_pct'), 1)} | "
                  f"{num(q.get('losses_per_episode'))} | {num(q.get('held_10_pct'), 1)} | "
                  f"{num(q.get('own_error_median_final_m'))} / {num(q.get('own_error_p95_final_m'))} |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
