#!/usr/bin/env bash
# One validation run of docs/EXPERIMENTS.md (round 2 setting): seeds 101-103, 1,000
# training / 30 test environments, random, the proposed method and forward, detection only.
#   [AMM=path/to/amm] scripts/validation_run.sh NAME LAYOUT [--set KEY=VALUE ...]   (LAYOUT: circular, road, rectangular)
# Writes out/validation/NAME and prints each method's detected % at the last step with its
# 95 % t interval, then the proposed method's value per seed (at t = T: 100 unless a
# --set changes episode.steps).
set -euo pipefail
cd "$(dirname "$0")/.."
name="$1"; layout="$2"; shift 2
out="out/validation/$name"
start=$(date +%s)
"${AMM:-build/amm}" run "scenarios/fig5_$layout.yaml" --out "$out" --no-figures --quiet \
  --set seed=101 --set seeds=3 \
  --set domain_shift.train_environments=1000 --set domain_shift.test_environments=30 \
  --set localization.local_radius=5 --set localization.dummy_maps=0 \
  --set 'methods=[random,lmd_rrt_axis_origin,forward]' "$@"
/usr/bin/python3 - "$out" "$name" $(( $(date +%s) - start )) <<'PY'
import csv, sys
out, name, secs = sys.argv[1:4]
curves = list(csv.DictReader(open(f"{out}/curves.csv")))
last = str(max(int(r["step"]) for r in curves))  # t = T (100 in the logged runs)
final = [r for r in curves if r["step"] == last]
seeds = [r for r in csv.DictReader(open(f"{out}/curves_by_seed.csv"))
         if r["step"] == last and r["method"] == "lmd_rrt_axis_origin"]
print(name, f"{secs}s", " ".join(
    f"{r['method']}={float(r['detected_pct']):.1f}[{float(r['detected_lo']):.1f},{float(r['detected_hi']):.1f}]" for r in final),
    "per-seed", "/".join(f"{float(r['detected_pct']):.1f}" for r in seeds))
PY
