# Fig. 5, road layout: a pole-lined road. The first pole stands at (0, 500); each next
# one r * spacing further along x (r ~ U[0,1)) until x passes end_x (about 2,000 poles).
# docs/SCENARIOS.md documents each key.
name: fig5_road
seed: 1
layouts:
  - type: road
    start: [0, 500]      # m
    end_x: 1000          # m
    spacing: 1.0         # m, the paper's delta L
    pole_radius: 0.1     # m
domain_shift:
  train_environments: 1000
  test_environments: 100
  train_change_fraction: 0.1
  test_change_fraction: 0.1
  appearance_probability: 0.5
robot:
  radius: 0.3
  orf: {rays: 360, resolution_deg: 1.0, max_range: 10.0}
episode:
  steps: 100
actions:
  translation_steps: [10, 20]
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
