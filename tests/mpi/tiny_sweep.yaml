# A sweep of the tiny MPI test scenario: 2 x 2 grid points (tests/mpi/mpi_test.sh).
scenario: tiny.yaml
name: tiny_sweep
set: ["layouts=[circular]", "methods=[random, lmd_code]", "seeds=2"]
grid:
  nnql.epochs: [1, 2]
  localization.dummy_maps: [0, 2]
