# sweep/: `amm sweep`: a base scenario at every point of a sweep file (docs/SWEEPS.md).
amm_module(sweep sweep.cpp)
target_link_libraries(amm_sweep PUBLIC amm::experiment amm::cluster)
