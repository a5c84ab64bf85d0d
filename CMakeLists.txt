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
option(AMM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(AMM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
if(AMM_NATIVE)
  add_compile_options(-march=native)
endif()
if(AMM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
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

add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(vpr)
add_subdirectory(agent)
add_subdirectory(eval)
add_subdirectory(render)
add_subdirectory(tools)

if(AMM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(AMM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
