# libFuzzer targets. Added by the top-level CMakeLists.txt when AMM_FUZZ is on (which
# compiles everything with -fsanitize=fuzzer-no-link,address,undefined; needs clang).
# Run them with scripts/fuzz.sh TARGET SECONDS; seed corpora are in tests/fuzz/corpus/.
foreach(target scenario pole_csv model)
  add_executable(${target}_fuzz ${target}_fuzz.cpp)
  target_link_libraries(${target}_fuzz PRIVATE amm::app amm::config)
  target_link_options(${target}_fuzz PRIVATE -fsanitize=fuzzer)
endforeach()
# The test-stage reader (experiment/stages.h).
add_executable(stage_fuzz stage_fuzz.cpp)
target_link_libraries(stage_fuzz PRIVATE amm::experiment)
target_link_options(stage_fuzz PRIVATE -fsanitize=fuzzer)
