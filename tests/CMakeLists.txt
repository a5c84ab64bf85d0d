find_package(GTest REQUIRED)
include(GoogleTest)

# amm_test(NAME SOURCES... LIBS ... [CLI]): one test program per module (tests/<module>/),
# one source file per concept (concept_test.cpp, after the source it tests); shared scenes
# and helpers are header-only in tests/support/ (included as "support/..."). CLI tests get the path of the `amm`
# program in AMM_BIN.
function(amm_test name)
  cmake_parse_arguments(T "CLI" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    AMM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    AMM_POLE_MAPS_DIR="${PROJECT_SOURCE_DIR}/data/poles")
  if(T_CLI)
    add_dependencies(${name} amm)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "AMM_BIN=$<TARGET_FILE:amm>")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

# tests/<module>/ mirrors the sources: one test program per module, one file per concept.
foreach(module IN ITEMS core sim vpr perception episode learning matching config cluster experiment
                        sweep render figures app cli)
  add_subdirectory(${module})
endforeach()

# Not a module: the docs (README.md, docs/*.md) held against the code.
add_subdirectory(docs)

# The browser episode viewer (`amm render --html`) in headless Chromium through Playwright
# (tests/browser/; scripts/setup.sh installs node, Debian's chromium and the pinned npm
# package). Registered whatever is installed: a missing piece fails it with what to do.
add_test(NAME browser.viewer
         COMMAND ${PROJECT_SOURCE_DIR}/tests/browser/run.sh $<TARGET_FILE:amm> ${CMAKE_CURRENT_BINARY_DIR}/browser)
set_tests_properties(browser.viewer PROPERTIES TIMEOUT 600 LABELS browser)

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
  # The executor contract over MPI processes (tests/mpi/executor_mpi_test.cpp): the same
  # checks as the in-process ranks of tests/cluster/executor_test.cpp.
  add_executable(executor_mpi_test mpi/executor_mpi_test.cpp)
  target_link_libraries(executor_mpi_test PRIVATE amm::cluster)
  target_include_directories(executor_mpi_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  foreach(n IN ITEMS 2 3 4)
    add_test(NAME mpi.executor.${n}
             COMMAND ${MPIRUN_PROGRAM} --allow-run-as-root --oversubscribe --quiet -n ${n}
                     $<TARGET_FILE:executor_mpi_test> ${n})
    set_tests_properties(mpi.executor.${n} PROPERTIES TIMEOUT 120 LABELS mpi)
  endforeach()
endif()
