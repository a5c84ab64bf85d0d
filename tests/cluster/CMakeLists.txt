amm_test(cluster_test SOURCES executor_test.cpp work_split_test.cpp
  LIBS amm::cluster)
