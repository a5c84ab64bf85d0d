find_package(GTest REQUIRED)
include(GoogleTest)

# amm_test(NAME SOURCES... LIBS ... [CLI]): one test program per module, one source file
# per concept (module_concept_test.cpp, after the source it tests); shared scenes and
# helpers are header-only in tests/support/. CLI tests get the path of the `amm`
# program in AMM_BIN.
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
amm_test(sim_test SOURCES sim_layout_test.cpp sim_range_finder_test.cpp sim_defs_test.cpp LIBS amm::sim box2d::box2d)
amm_test(agent_test SOURCES agent_episode_test.cpp agent_perception_test.cpp agent_state_index_test.cpp agent_nnql_test.cpp agent_neighbour_cache_test.cpp agent_model_test.cpp agent_reference_planners_test.cpp agent_defs_test.cpp LIBS amm::agent)
amm_test(scenario_test SOURCES scenario_test.cpp scenario_errors_test.cpp scenario_file_layout_test.cpp
  scenario_overrides_test.cpp scenario_to_yaml_test.cpp sweep_test.cpp LIBS amm::eval)
amm_test(experiment_test SOURCES experiment_test.cpp cli_test.cpp LIBS amm::eval CLI)
amm_test(localizer_test SOURCES matching_grid_index_test.cpp matching_rigid_fit_test.cpp matching_map_matcher_test.cpp
  matching_localizer_test.cpp matching_localizer_cli_test.cpp step_localizer_test.cpp LIBS amm::eval)
amm_test(vpr_test SOURCES vpr_hamming_test.cpp vpr_kmeans_recognizer_test.cpp vpr_place_classes_test.cpp
  vpr_kmajority_test.cpp vpr_place_classes_io_test.cpp vpr_rrf_test.cpp LIBS amm::vpr)
amm_test(render_test SOURCES render_canvas_test.cpp render_axes_test.cpp render_image_test.cpp
  render_episode_figure_test.cpp render_result_figure_test.cpp render_video_test.cpp LIBS amm::render)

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
