# cluster/: how a run's work is split over processes (MPI ranks, docs/SCALING.md).
amm_module(cluster work_split.cpp)
target_link_libraries(amm_cluster PUBLIC amm::core)
if(AMM_MPI)
  target_compile_definitions(amm_cluster PRIVATE AMM_MPI=1)
  target_link_libraries(amm_cluster PRIVATE MPI::MPI_CXX)
endif()
