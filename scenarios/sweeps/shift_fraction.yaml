# Stronger domain shift (docs/RESULTS.md, "Sensitivity"): fig5.yaml with 10, 30 and 50 %
# of the poles changed between the a-priori map and the test environment (and in the
# training environments), 10 replicates; the ICS methods are compared, paired, with
# lmd_rrt_axis (output.baselines) and with random.
#   amm sweep scenarios/sweeps/shift_fraction.yaml --out out/sweep_shift_fraction
name: shift_fraction
scenario: ../fig5.yaml
set:
  - methods=[random, forward, lmd_rrt_axis, lmd_rrt_axis_origin]
  - output.baselines=[lmd_rrt_axis]
  - seeds=10
points:
  - [domain_shift.train_change_fraction=0.1, domain_shift.test_change_fraction=0.1]
  - [domain_shift.train_change_fraction=0.3, domain_shift.test_change_fraction=0.3]
  - [domain_shift.train_change_fraction=0.5, domain_shift.test_change_fraction=0.5]
# No paired_with: each shift fraction has its own test environments (docs/SWEEPS.md).
