amm_test(cli_test SOURCES cli_test.cpp hardening_test.cpp hardening_round3_test.cpp render_test.cpp
  LIBS amm::experiment amm::render CLI)
