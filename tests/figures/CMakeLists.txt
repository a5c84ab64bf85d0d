amm_test(figures_test SOURCES episode_viewer_test.cpp experiment_figures_test.cpp sweep_figures_test.cpp
  LIBS amm::figures)
