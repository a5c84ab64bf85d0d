amm_test(matching_test SOURCES grid_index_test.cpp localizer_test.cpp map_matcher_test.cpp map_matcher_fast_test.cpp rigid_fit_test.cpp
  scan_registration_test.cpp pose_tracker_test.cpp
  LIBS amm::matching)
