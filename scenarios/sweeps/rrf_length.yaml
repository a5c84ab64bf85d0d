# Sensitivity to the RRF length T (docs/RESULTS.md, "Sensitivity"): fig5.yaml's proposed
# method with the top 3, 5, 10 (fig5.yaml) and 20 ranked classes, 10 replicates.
#   amm sweep scenarios/sweeps/rrf_length.yaml --out out/sweep_rrf_length
name: rrf_length
scenario: ../fig5.yaml
set:
  - methods=[random, forward, lmd_rrt_axis_origin]
  - seeds=10
grid:
  rrf.top: [3, 5, 10, 20]
# every point's methods paired, episode by episode, with point 2 (T = 10): sweep_pairs.csv
paired_with: 2
