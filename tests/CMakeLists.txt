find_package(GTest REQUIRED)
include(GoogleTest)

# amm_test(NAME SOURCES... LIBS ... [CLI]): one test program per module; CLI tests get
# the path of the `amm` program in AMM_BIN.
function(amm_test name)
  cmake_parse_arguments(T "CLI" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    AMM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    AMM_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  if(T_CLI)
    add_dependencies(${name} amm)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "AMM_BIN=$<TARGET_FILE:amm>")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

amm_test(core_test SOURCES core_test.cpp core_statistics_test.cpp LIBS amm::core)
amm_test(sim_test SOURCES sim_layout_test.cpp sim_range_finder_test.cpp LIBS amm::sim box2d::box2d)
amm_test(agent_test SOURCES agent_episode_test.cpp agent_perception_test.cpp agent_state_index_test.cpp agent_nnql_test.cpp agent_neighbour_cache_test.cpp agent_model_test.cpp agent_reference_planners_test.cpp LIBS amm::agent)
amm_test(scenario_test SOURCES scenario_test.cpp sweep_test.cpp LIBS amm::eval)
amm_test(experiment_test SOURCES experiment_test.cpp cli_test.cpp LIBS amm::eval CLI)
amm_test(localizer_test SOURCES localizer_test.cpp step_localizer_test.cpp LIBS amm::eval)
amm_test(vpr_test SOURCES vpr_test.cpp LIBS amm::vpr)
amm_test(render_test SOURCES render_test.cpp LIBS amm::render)

# MPI: `mpirun -n N amm run` and `amm sweep` against one process, byte for byte, and a
# failing rank (docs/SCALING.md). Not under the sanitizers: Open MPI is not built with
# them and LeakSanitizer reports its internal allocations (docs/SCALING.md, "Tests").
find_program(MPIRUN_PROGRAM NAMES mpirun mpiexec)
if(AMM_MPI AND MPIRUN_PROGRAM AND NOT AMM_SANITIZE)
  foreach(mode IN ITEMS "run;2" "run;3" "sweep;2" "fail;3" "interrupt;2")
    list(GET mode 0 m)
    list(GET mode 1 n)
    add_test(NAME mpi.${m}.${n}
             COMMAND ${PROJECT_SOURCE_DIR}/tests/mpi/mpi_test.sh $<TARGET_FILE:amm> ${MPIRUN_PROGRAM} ${m} ${n})
    set_tests_properties(mpi.${m}.${n} PROPERTIES TIMEOUT 600 LABELS mpi)
  endforeach()
endif()
