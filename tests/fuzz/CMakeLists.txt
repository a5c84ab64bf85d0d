# libFuzzer targets. Added by the top-level CMakeLists.txt when AMM_FUZZ is on (which
# compiles everything with -fsanitize=fuzzer-no-link,address,undefined; needs clang).
# Run them with scripts/fuzz.sh.
add_executable(scenario_fuzz scenario_fuzz.cpp)
target_link_libraries(scenario_fuzz PRIVATE amm::eval)
target_link_options(scenario_fuzz PRIVATE -fsanitize=fuzzer)
