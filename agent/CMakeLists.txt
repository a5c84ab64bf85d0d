amm_module(agent
  action_set.cpp
  random_planner.cpp
  episode.cpp)
target_link_libraries(amm_agent PUBLIC amm::sim amm::core)
