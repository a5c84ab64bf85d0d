# episode/: actions, the planners' interface, the reference planners, the episode stepper
# and its records. Knows perception/, sim/ and core/; nothing here learns.
amm_module(episode
  action_set.cpp
  random_planner.cpp
  reference_planners.cpp
  episode.cpp
  executability.cpp
  frontier_planner.cpp)
target_link_libraries(amm_episode PUBLIC amm::perception amm::sim amm::core)
