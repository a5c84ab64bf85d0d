amm_test(sim_test SOURCES defs_test.cpp layout_test.cpp range_finder_test.cpp
  LIBS amm::sim box2d::box2d)
