amm_test(figures_test SOURCES experiment_figures_test.cpp LIBS amm::figures)
