#!/usr/bin/env python3
"""How a policy moves, from `amm render --trace` files (docs/EXPERIMENTS.md, round 4).

    scripts/trace_moves.py DIR [--road-ends X0,X1]   # DIR holds METHOD.K.csv (scripts/trace_episodes.sh)

Per method: episodes and mean final detections; moves by length (10, 14 = 10 x 10
diagonal, 20, 22 = 20 x 10, 28 = 20 x 20 m); each move against the one before it:
continue (less than 30 degrees), turn, reverse (more than 150 degrees); reversals per episode, the new
poles of the step before a reversal, and the steps from a reversal until a step detects
3 or more new poles again; the steps that detect fewer than 3 new poles ("wasted"), by
the kind of move that led to them, with (--road-ends) how many lie within 20 m of x = X0
or X1, and the first such step of the median episode.
"""
import collections
import csv
import glob
import math
import os
import sys

COS30 = math.cos(math.radians(30))  # continue below 30 degrees, reverse above 150


def analyse(files, ends):
    lengths, kinds, wasted = collections.Counter(), collections.Counter(), collections.Counter()
    final, before_rev, lost, first_wasted = [], [], [], []
    for f in files:
        rows = list(csv.DictReader(open(f)))
        final.append(int(rows[-1]["detected"]))
        moves = [(float(r["move_x"]), float(r["move_y"])) for r in rows]
        prev, first = None, len(rows)
        for t in range(1, len(rows)):
            m = moves[t]
            length = math.hypot(*m)
            if length < 1e-6:
                kinds["stay"] += 1
                continue
            lengths[round(length)] += 1
            if prev is not None:
                c = (m[0] * prev[0] + m[1] * prev[1]) / (length * math.hypot(*prev))
                kind = "continue" if c > COS30 else "reverse" if c < -COS30 else "turn"
                kinds[kind] += 1
                if int(rows[t]["new_poles"]) < 3:
                    wasted[kind] += 1
                    first = min(first, t)
                    x = float(rows[t]["x"])
                    if ends and min(abs(x - ends[0]), abs(x - ends[1])) <= 20:
                        wasted["near an end"] += 1
                if kind == "reverse":
                    before_rev.append(int(rows[t - 1]["new_poles"]))
                    k = t
                    while k < len(rows) and int(rows[k]["new_poles"]) < 3:
                        k += 1
                    lost.append(k - t)
            prev = m
        first_wasted.append(first)
    return lengths, kinds, wasted, final, before_rev, lost, sorted(first_wasted)


def main(argv):
    ends = None
    if len(argv) == 4 and argv[2] == "--road-ends":
        ends = [float(v) for v in argv[3].split(",")]
        argv = argv[:2]
    if len(argv) != 2 or (ends is not None and len(ends) != 2):
        sys.exit(__doc__)
    by_method = collections.defaultdict(list)
    for f in sorted(glob.glob(os.path.join(argv[1], "*.csv"))):
        by_method[os.path.basename(f).split(".")[0]].append(f)
    if not by_method:
        sys.exit(f"trace_moves.py: no METHOD.K.csv files in {argv[1]}")
    for method, files in by_method.items():
        lengths, kinds, wasted, final, before_rev, lost, first_wasted = analyse(files, ends)
        n = sum(v for k, v in kinds.items() if k != "stay")
        print(f"{method}: {len(files)} episodes, mean final detected {sum(final) / len(final):.1f}")
        print("  moves by length (m):", ", ".join(f"{k}: {v}" for k, v in sorted(lengths.items())))
        print("  against the previous move:", ", ".join(f"{k} {kinds[k]} ({100 * kinds[k] / max(1, n):.1f} %)"
                                                      for k in ("continue", "turn", "reverse")),
              f"(stays {kinds['stay']})")
        if before_rev:
            print(f"  reversals per episode {len(before_rev) / len(files):.1f}; new poles the step before "
                  f"{sum(before_rev) / len(before_rev):.2f}; steps until >= 3 new poles again "
                  f"{sum(lost) / len(lost):.1f}")
        print("  wasted steps (< 3 new poles) after:", ", ".join(f"{k} {wasted[k]}" for k in ("continue", "turn", "reverse")),
              f"(near an end: {wasted['near an end']})" if ends else "",
              f"; first wasted step, median episode: {first_wasted[len(first_wasted) // 2]}")


if __name__ == "__main__":
    main(sys.argv)
