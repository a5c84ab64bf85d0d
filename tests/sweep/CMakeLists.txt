amm_test(sweep_test SOURCES sweep_test.cpp
  LIBS amm::sweep)
