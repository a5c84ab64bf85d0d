# figures/: an experiment's results and episodes drawn with render/.
amm_module(figures experiment_figures.cpp episode_viewer.cpp sweep_figures.cpp)
target_link_libraries(amm_figures PUBLIC amm::experiment amm::render)
