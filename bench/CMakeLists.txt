# bench/: `amm bench` (simulator measurements against their baselines in the same run) and
# the Google Benchmark programs (docs/PERFORMANCE.md).
amm_module(bench bench.cpp)
target_link_libraries(amm_bench PUBLIC amm::experiment)

if(AMM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  function(amm_benchmark name)
    cmake_parse_arguments(B "SHARED_DATA" "" "LIBS" ${ARGN})
    add_executable(amm_bench_${name} ${name}_bench.cpp)
    target_link_libraries(amm_bench_${name} PRIVATE ${B_LIBS} benchmark::benchmark)
    if(B_SHARED_DATA)
      target_compile_definitions(amm_bench_${name} PRIVATE AMM_POLE_MAPS_DIR="${PROJECT_SOURCE_DIR}/data/poles")
    endif()
    set_target_properties(amm_bench_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  endfunction()
  amm_benchmark(sim SHARED_DATA LIBS amm::learning)
  amm_benchmark(nnql LIBS amm::learning)
  amm_benchmark(agent LIBS amm::learning)
  amm_benchmark(localizer SHARED_DATA LIBS amm::experiment)
  # vpr: ranking and clustering (OpenCV's cv::kmeans only as a measured baseline here).
  find_package(OpenCV REQUIRED COMPONENTS core)
  amm_benchmark(vpr LIBS amm::vpr opencv_core)
  target_include_directories(amm_bench_vpr PRIVATE ${OpenCV_INCLUDE_DIRS})
  # render: frames, figures and videos on OSMesa/llvmpipe.
  amm_benchmark(render LIBS amm::render)
endif()
