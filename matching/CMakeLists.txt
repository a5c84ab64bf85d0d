# matching/: map matching: RANSAC and exhaustive localizers, rigid fit, grid index. Uses
# only core, geometry and pole positions.
amm_module(matching
  grid_index.cpp
  rigid_fit.cpp
  map_matcher.cpp
  ransac_localizer.cpp
  exhaustive_localizer.cpp
  scan_registration.cpp
  pose_tracker.cpp)
target_link_libraries(amm_matching PUBLIC amm::core amm::sim)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
target_link_libraries(amm_matching PRIVATE Eigen3::Eigen)
