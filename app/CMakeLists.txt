# app/: front-end services shared by the command line and the Python module: environment
# references (ENV), poses, scans, and the `localize` CSV input and output.
amm_module(app cli_env.cpp localizer_cli.cpp)
target_link_libraries(amm_app PUBLIC amm::config amm::matching amm::sim amm::core)
