amm_module(agent
  action_set.cpp
  local_map.cpp
  ics.cpp
  descriptor.cpp
  perception.cpp
  state_index.cpp
  action_memory.cpp
  neighbour_cache.cpp
  nnql.cpp
  training.cpp
  model.cpp
  random_planner.cpp
  reference_planners.cpp
  episode.cpp)
target_link_libraries(amm_agent PUBLIC amm::sim amm::vpr amm::core)
