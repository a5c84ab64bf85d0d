# cli/: the `amm` program, its subcommands over the libraries below.
# One file per subcommand (cli/command.h), amm.cpp the dispatch and exit codes.
add_executable(amm amm.cpp common.cpp validate.cpp poles.cpp scan.cpp describe.cpp run.cpp render.cpp train.cpp
                   localize.cpp sweep.cpp bench.cpp)
target_link_libraries(amm PRIVATE amm::app amm::bench amm::figures amm::sweep amm::experiment CLI11::CLI11)
target_compile_definitions(amm PRIVATE AMM_VERSION="${PROJECT_VERSION}")
set_target_properties(amm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
