# cluster/: the executor a run's phases are handed to (one process, or MPI ranks), the
# split rule and the MPI transport (docs/SCALING.md).
amm_module(cluster executor.cpp work_split.cpp)
target_link_libraries(amm_cluster PUBLIC amm::core)
if(AMM_MPI)
  target_compile_definitions(amm_cluster PRIVATE AMM_MPI=1)
  target_link_libraries(amm_cluster PRIVATE MPI::MPI_CXX)
endif()
