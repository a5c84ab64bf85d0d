amm_test(perception_test SOURCES perception_test.cpp registration_test.cpp
  LIBS amm::perception)
