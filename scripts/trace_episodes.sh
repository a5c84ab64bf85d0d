#!/usr/bin/env bash
# Traces of test episodes, one CSV per episode, by default in the validation setting of
# docs/EXPERIMENTS.md (seed 101, 1,000 training / 30 test environments, detection only).
#   [AMM=path/to/amm] [SEED=101] [TESTS=30] [EPISODES=30] \
#     scripts/trace_episodes.sh OUT LAYOUT "METHOD ..." [--set KEY=VALUE ...]
# Trains each learned method's model once (OUT/models), then writes OUT/METHOD.K.csv for
# test episodes K = 0..EPISODES-1 with `amm render --trace`; read them with
# scripts/trace_moves.py OUT. Localization is switched off in effect (it never changes a
# move), so SEED=1 TESTS=100 replays the published run's first episodes of seed 1.
set -euo pipefail
cd "$(dirname "$0")/.."
out="$1"; layout="$2"; methods="$3"; shift 3
amm="${AMM:-build/amm}"; seed="${SEED:-101}"; tests="${TESTS:-30}"; episodes="${EPISODES:-30}"
sets=(--set "seed=$seed" --set domain_shift.train_environments=1000 --set "domain_shift.test_environments=$tests"
      --set localization.local_radius=5 --set localization.dummy_maps=0 "$@")
mkdir -p "$out/models"
for m in $methods; do
  case "$m" in lmd_*)
    model="$out/models/${layout}__${m}__seed${seed}.ammmodel"
    [ -f "$model" ] || "$amm" train "scenarios/fig5_$layout.yaml" --quiet --method "$m" --out "$model" "${sets[@]}";;
  esac
  for k in $(seq 0 $((episodes - 1))); do
    "$amm" render "scenarios/fig5_$layout.yaml" --quiet --method "$m" --episode "test:$k" --models "$out/models" \
      "${sets[@]}" --trace "$out/$m.$k.csv"
  done
done
