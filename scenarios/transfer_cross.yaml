# Cross-layout transfer (docs/RESULTS.md, "Transfer"): trained on two layouts, tested on
# the third. `amm run scenarios/transfer_cross.yaml --seeds 3`. transfer.yaml's
# configuration on the three Fig. 5 layouts; the proposed method trained in-domain on
# each, and as the three cross-layout transfers lmd_rrt_axis_origin@A+B
# (docs/SCENARIOS.md, "Cross-layout transfers"): one model trained on the training
# environments of layouts A and B together, tested on the third layout it never saw (and
# on its two source layouts), compared, paired, with the method trained in-domain. The
# road split (circular+rectangular) was fixed and run first: the road is where the
# learned planner is weakest against `forward` and where each one-layout transfer lost
# (transfer.yaml); the other two splits were added afterwards.
name: transfer_cross
seed: 1
layouts:
  - type: circular       # Fig. 5's park
    center: [500, 500]
    radius: 40
    count: 100
  - type: road           # Fig. 5's road
    start: [0, 500]
    end_x: 1000
    spacing: 1.0
  - type: rectangular    # Fig. 5's parking lot
    min: [400, 400]
    max: [600, 600]
    spacing: 1.0
domain_shift:
  train_environments: 1000
  test_environments: 50
  train_change_fraction: 0.1
  test_change_fraction: 0.1
  appearance_probability: 0.5
robot:
  radius: 0.3
  orf:
    rays: 360
    resolution_deg: 1.0
    max_range: 10.0
    range_noise: 0.0     # m, std dev on hit ranges
    dropout: 0.0         # probability a ray returns nothing
  odometry:
    translation_noise: 0.0    # std dev per metre moved
    rotation_noise_deg: 0.0   # std dev per move
episode:
  steps: 100
  start_attempts: 10000
  start_min_poles: 3
actions:
  translation_steps: [10, 20]
  rotations_deg: [0]
local_map:               # the agent's local map (odometry frame)
  merge_radius: 0.25     # m: a new landmark estimate this close updates a landmark
  cluster_gap: 0.3       # m: adjacent ray hits closer than this are one pole
  free_resolution: 0.25  # m: free-space grid cell
ics:                     # invariant coordinate system
  axis_step_deg: 1.0     # candidate axis angles, 1 degree apart
  bin_size: 1.0          # m: entropy histogram bins
  origin_snap: 1.0       # m: Td
descriptor:              # local map descriptor (LMD)
  grid: 8                # 8 x 8 cells
  cell: 5.0              # m (the paper: 1; see the header)
  projection_rows: 64    # D
  fold: 32               # Z
vpr:
  classes: 50            # K place classes (the paper: 10,000; see the header)
rrf:
  top: 10                # T ranked classes in the reciprocal-rank feature
nnql:
  alpha: 0.1
  gamma: 0.9
  rho: 2.0               # neighbour radius (L1 on RRFs)
  rho_insert: 0.0
  q0: 0.0
  epsilon_slope: 0.1     # epsilon = 1 / (0.1 (episode + 1) + 1)
  epsilon_offset: 1.0
  epochs: 1
  unseen: action_mean    # Q of an action with no neighbour at test time (the paper: q0)
localization:
  success_radius: 1.0    # m: a step is localized below this position error
  dummy_maps: 2          # candidate maps besides the a-priori map (the paper's dummy environments)
  local_radius: 0        # the whole local map ("the latest ego-centric local map")
  tracking: true         # verify the previous step's hypotheses first (docs/LOCALIZATION.md)
# RANDOM, the reference policy forward, the proposed method trained in-domain, and the
# proposed method with a model trained on each pair of the Fig. 5 layouts.
methods: [random, forward, lmd_rrt_axis_origin, lmd_rrt_axis_origin@circular+rectangular,
          lmd_rrt_axis_origin@circular+road, lmd_rrt_axis_origin@road+rectangular]
output:
  dir: ""                # "" means out/<name>
  episodes: 0            # no episode figures/videos
  early_steps: 30        # comparisons also over steps 0..30, the curves' rising phase
