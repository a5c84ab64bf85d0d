# eval/ holds three parts, each in its own folder (docs/DESIGN.md, "Modules"):
#   matching/  the map matcher: RANSAC and exhaustive localizers, rigid fit, grid index,
#              the `amm localize` CLI. Uses only core, geometry and pole positions, so it
#              is its own library (amm::matching) and cannot reach the rest of eval.
#   scenario/  the strict scenario loader (scenario.h is its public header).
#   runner/    the experiment runner: the run (experiment.cpp), the model cache
#              (models), the stage cache (stages), the step metric (step_localizer),
#              curves and comparisons (aggregate), the writers, sweeps, the split over
#              MPI ranks (work_split).
# method.h (the methods compared) is shared by the loader and the runner.
amm_module(matching
  matching/grid_index.cpp
  matching/rigid_fit.cpp
  matching/map_matcher.cpp
  matching/ransac_localizer.cpp
  matching/exhaustive_localizer.cpp
  matching/localizer_cli.cpp)
target_link_libraries(amm_matching PUBLIC amm::core amm::sim)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
target_link_libraries(amm_matching PRIVATE Eigen3::Eigen)

# The built-in quick scenario is the text of scenarios/quick.yaml, compiled in.
set(AMM_QUICK_YAML ${PROJECT_SOURCE_DIR}/scenarios/quick.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${AMM_QUICK_YAML})
file(READ ${AMM_QUICK_YAML} AMM_QUICK_YAML_TEXT)
configure_file(builtin_scenario.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenario.cpp @ONLY)

amm_module(eval
  scenario/text.cpp
  scenario/source.cpp
  scenario/yaml_tree.cpp
  scenario/overrides.cpp
  scenario/reader.cpp
  scenario/schema.cpp
  scenario/layouts.cpp
  scenario/parse.cpp
  scenario/loader.cpp
  scenario/to_yaml.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenario.cpp
  method.cpp
  runner/experiment.cpp
  runner/models.cpp
  runner/stages.cpp
  runner/aggregate.cpp
  runner/writers.cpp
  runner/step_localizer.cpp
  runner/work_split.cpp
  runner/sweep.cpp)
target_link_libraries(amm_eval PUBLIC amm::agent amm::matching PRIVATE yaml-cpp)

# MPI (docs/SCALING.md): the same program splits a run over the ranks of `mpirun`.
if(AMM_MPI)
  target_compile_definitions(amm_eval PRIVATE AMM_MPI=1)
  target_link_libraries(amm_eval PRIVATE MPI::MPI_CXX)
endif()
