# The origin adjustment exercised (docs/RESULTS.md, "Sensitivity"): fig5.yaml with the
# origin snap Td at 1 (the paper), 3 and 5 m, 10 replicates; lmd_rrt_axis_origin is
# compared, paired, with lmd_rrt_axis (which has no origin adjustment, so Td does not
# change it) and with random.
#   amm sweep scenarios/sweeps/origin_snap.yaml --out out/sweep_origin_snap
name: origin_snap
scenario: ../fig5.yaml
set:
  - methods=[random, forward, lmd_rrt_axis, lmd_rrt_axis_origin]
  - output.baselines=[lmd_rrt_axis]
  - seeds=10
grid:
  ics.origin_snap: [1.0, 3.0, 5.0]
# every point's methods paired, episode by episode, with point 0 (Td = 1 m): sweep_pairs.csv
paired_with: 0
