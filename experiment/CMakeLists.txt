# experiment/: the run: the model cache (models), the stage cache (stages), the step
# metric (step_localizer) and the localizing training rewards (training_reward), curves and comparisons (aggregate), the writers.
amm_module(experiment
  experiment.cpp
  models.cpp
  stages.cpp
  aggregate.cpp
  writers.cpp
  step_localizer.cpp
  training_reward.cpp)
target_link_libraries(amm_experiment PUBLIC amm::config amm::cluster amm::learning amm::matching)
