cmake_minimum_required(VERSION 3.22)
project(amm VERSION 0.1.0 LANGUAGES CXX)

# Release by default: users measure speed, and the benchmarks assume it.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(AMM_NATIVE "Compile with -march=native (not portable; off by default)" OFF)
option(AMM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AMM_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(AMM_TSAN "Build with ThreadSanitizer (.ci/run: the threaded tests)" OFF)
# The Python module with libFuzzer's coverage instrumentation and UBSan in trap mode (no
# runtime to load into the interpreter), for tests/fuzz/python_args_fuzz.py under atheris
# (scripts/fuzz.sh python; docs/RELIABILITY.md). Needs clang; only the module is built.
option(AMM_PYFUZZ "Build the Python module for fuzzing its argument conversion (needs clang)" OFF)
option(AMM_WERROR "Treat compiler warnings as errors (.ci/run turns it on)" OFF)
option(AMM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(AMM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

# The Python module `amm` (docs/PYTHON.md): on by default when pybind11 and a Python
# interpreter with its headers are found. Never with the sanitizers or the fuzzer: an
# ASan-instrumented extension cannot be loaded by an uninstrumented interpreter.
set(AMM_PYTHON_DEFAULT OFF)
if(NOT AMM_SANITIZE AND NOT AMM_FUZZ AND NOT AMM_TSAN)
  # The interpreter: the project's venv .venv/ (scripts/setup.sh makes it) when it has
  # NumPy, else the first python3 on PATH that has NumPy (the module needs it at run
  # time), else Debian's /usr/bin/python3; -DPython3_EXECUTABLE=... overrides
  # (docs/PYTHON.md, "The interpreter").
  if(NOT DEFINED Python3_EXECUTABLE)
    find_program(AMM_PYTHON3_ON_PATH NAMES python3)
    foreach(candidate ${PROJECT_SOURCE_DIR}/.venv/bin/python3 ${AMM_PYTHON3_ON_PATH} /usr/bin/python3)
      if(EXISTS "${candidate}")
        execute_process(COMMAND "${candidate}" -c "import numpy" RESULT_VARIABLE numpy_missing
                        OUTPUT_QUIET ERROR_QUIET)
        if(numpy_missing EQUAL 0)
          set(Python3_EXECUTABLE "${candidate}" CACHE FILEPATH "Python interpreter of the amm module")
          break()
        endif()
      endif()
    endforeach()
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
  if(Python3_FOUND)
    find_package(pybind11 CONFIG QUIET)
    if(pybind11_FOUND)
      set(AMM_PYTHON_DEFAULT ON)
    endif()
  endif()
endif()
option(AMM_PYTHON "Build the Python module amm into build/python/amm/ (needs pybind11)" ${AMM_PYTHON_DEFAULT})
if(AMM_PYTHON AND (AMM_SANITIZE OR AMM_FUZZ OR AMM_TSAN))
  message(STATUS "AMM_PYTHON is off with AMM_SANITIZE/AMM_FUZZ (ASan and a Python interpreter do not mix)")
  set(AMM_PYTHON OFF)
endif()
if(AMM_PYTHON)
  # The module libraries are static and end up inside a shared extension module.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
if(AMM_WERROR)
  # GCC 12's -Wrestrict misfires inside libstdc++'s std::string assignment and
  # concatenation at -O3 (GCC bug 105329, fixed in GCC 13): it stays a warning.
  add_compile_options(-Werror -Wno-error=restrict)
endif()
if(AMM_NATIVE)
  add_compile_options(-march=native)
endif()
if(AMM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(AMM_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(AMM_PYFUZZ)
  # No stack-depth counter: clang 14 emits a __sancov_lowest_stack that atheris's newer
  # libFuzzer no longer defines (the module would not load).
  add_compile_options(-fsanitize=fuzzer-no-link -fno-sanitize-coverage=stack-depth -fsanitize=undefined
                      -fsanitize-trap=undefined -fno-sanitize=vptr -fno-omit-frame-pointer)
endif()
if(AMM_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(box2d REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)

# MPI: on when found (docs/SCALING.md); without it `amm` runs on one process, as always.
find_package(MPI COMPONENTS CXX QUIET)
option(AMM_MPI "Split runs over MPI ranks (mpirun -n N amm run ...)" ${MPI_CXX_FOUND})
if(AMM_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "AMM_MPI is ON but no MPI was found (Debian: libopenmpi-dev)")
endif()
message(STATUS "amm: MPI ${AMM_MPI}")

# Every module is a library; the include root is the repository, so headers are
# named by module: #include "sim/world.h".
function(amm_module name)
  add_library(amm_${name} ${ARGN})
  target_include_directories(amm_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  add_library(amm::${name} ALIAS amm_${name})
endfunction()

# One folder per pipeline stage, each its own library, listed from the ground floor up
# (docs/DESIGN.md, "Modules": a folder includes only folders listed before it).
foreach(module IN ITEMS core sim vpr perception episode learning matching config cluster
                        experiment sweep render figures app bench)
  add_subdirectory(${module})
endforeach()
add_subdirectory(cli)

if(AMM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(AMM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# After enable_testing(): the module registers its pytest suite with ctest.
if(AMM_PYTHON)
  add_subdirectory(python)
endif()
