# config/: the scenario (scenario.h is its public header), the methods compared (method.h),
# and the strict loader, one file per concept: YAML tree, --set overrides, typed reader,
# schema, layouts, parse.

# The built-in quick scenario is the text of scenarios/quick.yaml, compiled in.
set(AMM_QUICK_YAML ${PROJECT_SOURCE_DIR}/scenarios/quick.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${AMM_QUICK_YAML})
file(READ ${AMM_QUICK_YAML} AMM_QUICK_YAML_TEXT)
configure_file(builtin_scenario.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenario.cpp @ONLY)

amm_module(config
  text.cpp
  source.cpp
  yaml_tree.cpp
  overrides.cpp
  reader.cpp
  schema.cpp
  layouts.cpp
  parse.cpp
  loader.cpp
  to_yaml.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenario.cpp
  method.cpp)
target_link_libraries(amm_config PUBLIC amm::learning amm::matching PRIVATE yaml-cpp)
