# Sensitivity to the number of place classes K (docs/RESULTS.md, "Sensitivity"):
# fig5.yaml's proposed method at K = 10, 50 (fig5.yaml), 200 and 1000, 10 replicates.
#   amm sweep scenarios/sweeps/place_classes.yaml --out out/sweep_place_classes
name: place_classes
scenario: ../fig5.yaml
set:
  - methods=[random, forward, lmd_rrt_axis_origin]
  - seeds=10
grid:
  vpr.classes: [10, 50, 200, 1000]
# every point's methods paired, episode by episode, with point 1 (K = 50): sweep_pairs.csv
paired_with: 1
