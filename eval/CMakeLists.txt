# The built-in quick scenario is the text of scenarios/quick.yaml, compiled in.
set(AMM_QUICK_YAML ${PROJECT_SOURCE_DIR}/scenarios/quick.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${AMM_QUICK_YAML})
file(READ ${AMM_QUICK_YAML} AMM_QUICK_YAML_TEXT)
configure_file(builtin_scenario.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenario.cpp @ONLY)

amm_module(eval
  scenario.cpp
  experiment.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenario.cpp)
target_link_libraries(amm_eval PUBLIC amm::agent PRIVATE yaml-cpp)
