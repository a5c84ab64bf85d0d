amm_test(vpr_test SOURCES hamming_test.cpp kmajority_test.cpp kmeans_recognizer_test.cpp place_classes_io_test.cpp place_classes_test.cpp rrf_test.cpp
  LIBS amm::vpr)
