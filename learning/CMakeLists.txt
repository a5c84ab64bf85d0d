# learning/: NNQL (nearest-neighbour Q-learning) over RRF states, its memories and exact
# nearest-neighbour indexes, training and model files.
amm_module(learning
  state_index.cpp
  action_memory.cpp
  neighbour_cache.cpp
  nnql.cpp
  ground_feature.cpp
  training.cpp
  model.cpp)
target_link_libraries(amm_learning PUBLIC amm::episode amm::perception amm::vpr amm::sim amm::core)
