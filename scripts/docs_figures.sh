#!/usr/bin/env bash
# Regenerates the figures shown in the README (docs/images/) from the published
# 5-seed paper-scale run: scripts/docs_figures.sh [OUT_DIR]   (default out/fig5;
# reuses its finished models and stages, so after the run it only redraws)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-out/fig5}"
scripts/build.sh build
build/amm run scenarios/fig5.yaml --seeds 5 --out "$out"
mkdir -p docs/images
cp "$out/fig5.png" docs/images/fig5.png
cp "$out/fig5.pdf" docs/images/fig5.pdf   # the same drawing as a vector file (cairo)
cp "$out/episodes/circular__lmd_rrt_axis_origin__test0.png" docs/images/episode_circular.png
echo "updated docs/images/fig5.png, docs/images/fig5.pdf and docs/images/episode_circular.png"
