# A small sweep (docs/SWEEPS.md): the quick scenario's circular layout, reduced, at every
# combination of two Q-learning epoch counts and two numbers of dummy maps.
#   amm sweep scenarios/sweeps/example.yaml --out out/sweep_example
#   mpirun -n 2 amm sweep scenarios/sweeps/example.yaml --out out/sweep_example --threads 1
# writes out/sweep_example/sweep.csv (a row per point, layout and method, with 95 %
# intervals) and each point's own run folder, out/sweep_example/pointK/.
name: sweep_example
scenario: ../quick.yaml
set:
  - layouts=[circular]
  - domain_shift.train_environments=40
  - domain_shift.test_environments=6
  - episode.steps=20
  - vpr.classes=200
  - methods=[random, lmd_rrt_axis_origin]
  - seeds=2
grid:
  nnql.epochs: [1, 3]
  localization.dummy_maps: [0, 2]
