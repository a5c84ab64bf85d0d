amm_test(cli_test SOURCES cli_test.cpp
  LIBS amm::experiment CLI)
