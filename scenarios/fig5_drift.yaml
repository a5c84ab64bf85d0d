# Fig. 5 under the drift a real robot has: `amm run scenarios/fig5_drift.yaml --seeds 5`.
# fig5.yaml (the configuration that learns) with noisy sensing, models trained with the same
# noise: odometry 2 % of the distance moved and 1 degree per move (std devs), range noise
# 0.02 m, ray dropout 0.05; the local map registered scan to map and the drift localizer
# (docs/LOCALIZATION.md, "Registered local map" and "Drift localizer"). The paper's reading
# (one RANSAC of the whole local map per step) is localization.mode: global.
name: fig5_drift
seed: 1
layouts:
  - type: circular       # a park: poles on a circle, one per sector, jittered
    center: [500, 500]
    radius: 40
    count: 100
  - type: road           # a road: poles along x, increments r * spacing
    start: [0, 500]
    end_x: 1000
    spacing: 1.0
  - type: rectangular    # a parking lot: poles along the perimeter
    min: [400, 400]
    max: [600, 600]
    spacing: 1.0
domain_shift:
  train_environments: 1000
  test_environments: 100
  train_change_fraction: 0.1
  test_change_fraction: 0.1
  appearance_probability: 0.5
robot:
  radius: 0.3
  orf:
    rays: 360
    resolution_deg: 1.0
    max_range: 10.0
    range_noise: 0.02    # m, std dev on hit ranges
    dropout: 0.05        # probability a ray returns nothing
  odometry:
    translation_noise: 0.02   # std dev per metre moved
    rotation_noise_deg: 1.0   # std dev per move
episode:
  steps: 100
  start_attempts: 10000
actions:
  translation_steps: [10, 20]
  rotations_deg: [0]
local_map:               # the agent's local map (odometry frame)
  merge_radius: 0.25     # m: a new landmark estimate this close updates a landmark
  cluster_gap: 0.3       # m: adjacent ray hits closer than this are one pole
  free_resolution: 0.25  # m: free-space grid cell
  registration: scan_to_map  # each scan registered against the map before it is merged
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
  mode: track            # the drift localizer: search, then track per candidate map
  track_window_scans: 5  # the landmarks of the last 5 scans are matched
# The paper's four methods: RANDOM and LMD+RRT without adjustment, with the axis
# adjusted, and with axis and origin adjusted (the proposed one); then the two
# reference policies (drawn dashed, never counted as the paper's methods).
methods: [random, lmd_rrt_none, lmd_rrt_axis, lmd_rrt_axis_origin, forward, greedy_oracle]
output:
  dir: ""                # "" means out/<name>
  episodes: 1            # episode figures/videos per layout and method
  early_steps: 30        # comparisons also over steps 0..30, the curves' rising phase
