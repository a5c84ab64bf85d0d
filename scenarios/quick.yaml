# The built-in quick scenario: `amm run` with no file runs this (compiled in from this
# file by config/CMakeLists.txt; keep it free of at-signs, which CMake would substitute).
# It takes well under a minute: the paper's three layouts and every method, with fewer
# environments and place classes than the paper (scenarios/fig5.yaml is the full scale).
# Every key is documented in docs/SCENARIOS.md; keys not given keep their defaults.
name: quick
seed: 1
layouts: [circular, road, rectangular]   # each with the paper's default geometry
domain_shift:
  train_environments: 100   # paper: 1000
  test_environments: 10     # paper: 100
episode:
  steps: 50                 # paper: 100
descriptor:
  cell: 5.0 # as fig5.yaml (the paper: 1)
vpr:
  classes: 50               # as fig5.yaml (the paper: 10000)
nnql:
  unseen: action_mean       # as fig5.yaml (the paper: q0)
methods: [random, lmd_rrt_none, lmd_rrt_axis, lmd_rrt_axis_origin, lmd_code, forward, greedy_oracle]
output:
  episodes: 1               # episode figure and video per layout and method
localization:
  local_radius: 0           # the whole local map, as at paper scale
