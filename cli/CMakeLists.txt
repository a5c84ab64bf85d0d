# cli/: the `amm` program, its subcommands over the libraries below.
add_executable(amm amm.cpp)
target_link_libraries(amm PRIVATE amm::app amm::bench amm::figures amm::sweep amm::experiment CLI11::CLI11)
target_compile_definitions(amm PRIVATE AMM_VERSION="${PROJECT_VERSION}")
set_target_properties(amm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
