amm_test(core_test SOURCES core_test.cpp statistics_test.cpp run_metrics_test.cpp
  LIBS amm::core)
