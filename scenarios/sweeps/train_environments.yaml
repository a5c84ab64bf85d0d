# Sensitivity to the number of training environments (docs/RESULTS.md, "Sensitivity"):
# fig5.yaml's proposed method trained on 250, 500, 1000 (fig5.yaml) and 2000
# environments, 10 replicates.
#   amm sweep scenarios/sweeps/train_environments.yaml --out out/sweep_train_environments
name: train_environments
scenario: ../fig5.yaml
set:
  - methods=[random, forward, lmd_rrt_axis_origin]
  - seeds=10
grid:
  domain_shift.train_environments: [250, 500, 1000, 2000]
# No paired_with: a test environment's source map is drawn among the training environments, so each value has its own test environments (docs/SWEEPS.md).
