# A run of a few seconds for the MPI tests (tests/mpi/mpi_test.sh): two layouts, three
# learned methods, 7 test environments (uneven shards for 2 and 3 ranks).
name: tiny
seed: 5
layouts:
  - circular
  - type: circular
    name: small_circle
    radius: 30
    count: 40
domain_shift:
  train_environments: 16
  test_environments: 7
episode:
  steps: 12
vpr:
  classes: 40
methods: [random, lmd_rrt_none, lmd_rrt_axis_origin, lmd_code]
localization:
  local_radius: 20
output:
  bootstrap_resamples: 500
