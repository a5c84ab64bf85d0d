# The Python module `amm` (docs/PYTHON.md): a pybind11 extension `amm._amm` plus the
# pure-Python package amm/ (Env and spaces), laid out in build/python/amm/ so that
# PYTHONPATH=build/python python3 -c "import amm" works after a build.
find_package(Python3 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

set(AMM_PY_DIR ${PROJECT_BINARY_DIR}/python/amm)
# Links the libraries only: app/ holds the environment, scan and localize helpers it
# shares with the `amm` program.
pybind11_add_module(amm_python MODULE NO_EXTRAS amm_module.cpp arguments.cpp functions.cpp env_core.cpp)
target_link_libraries(amm_python PRIVATE amm::app amm::experiment amm::render)
set_target_properties(amm_python PROPERTIES
  OUTPUT_NAME _amm
  LIBRARY_OUTPUT_DIRECTORY ${AMM_PY_DIR})

# The pure-Python files are copied next to the extension at build time.
set(AMM_PY_SOURCES __init__.py env.py spaces.py policies.py registration.py)
foreach(f ${AMM_PY_SOURCES})
  add_custom_command(OUTPUT ${AMM_PY_DIR}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/amm/${f} ${AMM_PY_DIR}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/amm/${f})
  list(APPEND AMM_PY_OUTPUTS ${AMM_PY_DIR}/${f})
endforeach()
add_custom_target(amm_python_files ALL DEPENDS ${AMM_PY_OUTPUTS})
add_dependencies(amm_python amm_python_files)

# The pytest suite (tests/python/) runs under ctest, so scripts/test.sh and CI run it
# whenever the module is built. pytest exits 5 when it collects no test: that fails too.
if(AMM_BUILD_TESTS)
  add_test(NAME python_pytest
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python_pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;AMM_BIN=$<TARGET_FILE:amm>;AMM_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    TIMEOUT 600)
endif()

# `pip install .` (pyproject.toml, scikit-build-core): the extension into the package
# (its .py files come from python/amm/ by wheel.packages) and the `amm` program into the
# environment's bin/.
if(SKBUILD)
  install(TARGETS amm_python LIBRARY DESTINATION amm COMPONENT python)
  install(TARGETS amm RUNTIME DESTINATION ${SKBUILD_SCRIPTS_DIR} COMPONENT python)
endif()
