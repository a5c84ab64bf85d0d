amm_test(learning_test SOURCES defs_test.cpp model_test.cpp neighbour_cache_test.cpp nnql_test.cpp state_index_test.cpp
  training_test.cpp ground_feature_test.cpp
  LIBS amm::learning)
