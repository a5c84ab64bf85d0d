amm_test(episode_test SOURCES episode_test.cpp reference_planners_test.cpp
  LIBS amm::episode)
