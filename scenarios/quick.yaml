# The built-in quick scenario: `amm run` with no file runs this (compiled in from this
# file by eval/CMakeLists.txt; keep it free of at-signs, which CMake would substitute).
# It takes seconds: the paper's three layouts with fewer environments.
# Every key is documented in docs/SCENARIOS.md; keys not given keep their defaults.
name: quick
seed: 1
layouts: [circular, road, rectangular]   # each with the paper's default geometry
domain_shift:
  train_environments: 100   # paper: 1000
  test_environments: 20     # paper: 100
