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
  experiment.cpp
  step_localizer.cpp
  method.cpp
  grid_index.cpp
  rigid_fit.cpp
  map_matcher.cpp
  ransac_localizer.cpp
  exhaustive_localizer.cpp
  localizer_cli.cpp
  work_split.cpp
  sweep.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenario.cpp)
target_link_libraries(amm_eval PUBLIC amm::agent PRIVATE yaml-cpp)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
target_link_libraries(amm_eval PRIVATE Eigen3::Eigen)

# MPI (docs/SCALING.md): the same program splits a run over the ranks of `mpirun`.
if(AMM_MPI)
  target_compile_definitions(amm_eval PRIVATE AMM_MPI=1)
  target_link_libraries(amm_eval PRIVATE MPI::MPI_CXX)
endif()
