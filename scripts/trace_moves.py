#!/usr/bin/env python3
"""How a policy moves, from `amm render --trace` files (docs/EXPERIMENTS.md, round 4).

    scripts/trace_moves.py DIR          # DIR holds METHOD.K.csv files (scripts/trace_episodes.sh)

Per method: episodes and mean final detections; moves by length (10, 14 = 10 x 10
diagonal, 20, 22 = 20 x 10, 28 = 20 x 20 m); each move against the one before it:
continue (cosine > 0.7), turn, reverse (cosine < -0.7); reversals per episode, the new
poles of the step before a reversal, and the steps from a reversal until a step detects
3 or more new poles again.
"""
import collections
import csv
import glob
import math
import os
import sys


def analyse(files):
    lengths, kinds = collections.Counter(), collections.Counter()
    final, before_rev, lost = [], [], []
    for f in files:
        rows = list(csv.DictReader(open(f)))
        final.append(int(rows[-1]["detected"]))
        moves = [(float(r["move_x"]), float(r["move_y"])) for r in rows]
        prev = None
        for t in range(1, len(rows)):
            m = moves[t]
            length = math.hypot(*m)
            if length < 1e-6:
                kinds["stay"] += 1
                continue
            lengths[round(length)] += 1
            if prev is not None:
                c = (m[0] * prev[0] + m[1] * prev[1]) / (length * math.hypot(*prev))
                kind = "continue" if c > 0.7 else "reverse" if c < -0.7 else "turn"
                kinds[kind] += 1
                if kind == "reverse":
                    before_rev.append(int(rows[t - 1]["new_poles"]))
                    k = t
                    while k < len(rows) and int(rows[k]["new_poles"]) < 3:
                        k += 1
                    lost.append(k - t)
            prev = m
    return lengths, kinds, final, before_rev, lost


def main(argv):
    if len(argv) != 2:
        sys.exit(__doc__)
    by_method = collections.defaultdict(list)
    for f in sorted(glob.glob(os.path.join(argv[1], "*.csv"))):
        by_method[os.path.basename(f).split(".")[0]].append(f)
    if not by_method:
        sys.exit(f"trace_moves.py: no METHOD.K.csv files in {argv[1]}")
    for method, files in by_method.items():
        lengths, kinds, final, before_rev, lost = analyse(files)
        n = sum(v for k, v in kinds.items() if k != "stay")
        print(f"{method}: {len(files)} episodes, mean final detected {sum(final) / len(final):.1f}")
        print("  moves by length (m):", ", ".join(f"{k}: {v}" for k, v in sorted(lengths.items())))
        print("  against the previous move:", ", ".join(f"{k} {100 * kinds[k] / max(1, n):.1f} %"
                                                      for k in ("continue", "turn", "reverse")),
              f"(stays {kinds['stay']})")
        if before_rev:
            print(f"  reversals per episode {len(before_rev) / len(files):.1f}; new poles the step before "
                  f"{sum(before_rev) / len(before_rev):.2f}; steps until >= 3 new poles again "
                  f"{sum(lost) / len(lost):.1f}")


if __name__ == "__main__":
    main(sys.argv)
