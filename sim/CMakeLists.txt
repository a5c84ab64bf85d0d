amm_module(sim
  pole_map.cpp
  layout.cpp
  environment.cpp
  world.cpp
  range_finder.cpp
  odometry.cpp)
target_link_libraries(amm_sim PUBLIC amm::core PRIVATE box2d::box2d)
