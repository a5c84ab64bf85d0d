# Fig. 5, circular layout: the paper's experiment on the circular park alone.
# A circle of R = 40 m around (500, 500) with N = 100 poles, one per sector (jittered).
# Every value the paper fixes is written out; docs/SCENARIOS.md documents each key.
name: fig5_circular
seed: 1
layouts:
  - type: circular
    center: [500, 500]   # m
    radius: 40           # m
    count: 100           # poles
    pole_radius: 0.1     # m
domain_shift:
  train_environments: 1000     # training environments per layout
  test_environments: 100       # test environments (each from a random training one)
  train_change_fraction: 0.1   # operations per training environment / prototype poles
  test_change_fraction: 0.1    # operations per test environment / its source's poles
  appearance_probability: 0.5  # else a removal
robot:
  radius: 0.3            # m
  orf:                   # omni-directional range finder
    rays: 360
    resolution_deg: 1.0
    max_range: 10.0      # m
episode:
  steps: 100             # T
actions:
  translation_steps: [10, 20]   # x, y in {0, +-10, +-20} m: 24 actions
  rotations_deg: [0]
localization:
  dummy_maps: 2          # candidate maps besides the a-priori map (the paper's dummy environments)
  local_radius: 0        # the whole local map (the paper's "latest local map")
descriptor:
  cell: 5.0 # m (the paper: 1); fig5.yaml's header and docs/EXPERIMENTS.md say why
vpr:
  classes: 50            # the paper: 10,000; fig5.yaml's header and docs/EXPERIMENTS.md say why
nnql:
  unseen: action_mean    # the paper: q0
methods: [random, lmd_rrt_none, lmd_rrt_axis, lmd_rrt_axis_origin, forward, greedy_oracle]
