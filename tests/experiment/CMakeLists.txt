amm_test(experiment_test SOURCES experiment_test.cpp phases_test.cpp step_localizer_test.cpp transfer_test.cpp
  training_reward_test.cpp
  LIBS amm::experiment)
