amm_test(app_test SOURCES localizer_cli_test.cpp
  LIBS amm::app)
