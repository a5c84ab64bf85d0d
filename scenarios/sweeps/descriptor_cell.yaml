# Sensitivity to the LMD cell size (docs/RESULTS.md, "Sensitivity"): fig5.yaml's proposed
# method at 1 (the paper), 2.5, 5 (fig5.yaml) and 10 m cells, 10 replicates.
#   amm sweep scenarios/sweeps/descriptor_cell.yaml --out out/sweep_descriptor_cell
name: descriptor_cell
scenario: ../fig5.yaml
set:
  - methods=[random, forward, lmd_rrt_axis_origin]
  - seeds=10
grid:
  descriptor.cell: [1.0, 2.5, 5.0, 10.0]
# every point's methods paired, episode by episode, with point 2 (5 m): sweep_pairs.csv
paired_with: 2
