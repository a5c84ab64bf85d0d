# vpr: place classes (k-means codebook), ranking, reciprocal-rank features (docs/VPR.md).
# Knows only descriptors: nothing here includes sim/ or anything above it.
#
# faiss comes from Debian's libfaiss-dev (a static library whose CMake config needs
# OpenMP::OpenMP_CXX and links the system BLAS/LAPACK; with libopenblas0-pthread
# installed the BLAS alternative is OpenBLAS). faiss's headers are compiled in
# faiss_kmeans.cpp only and never reach the public headers.
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(faiss REQUIRED)

amm_module(vpr
  hamming.cpp
  place_classes.cpp
  place_classes_io.cpp
  faiss_kmeans.cpp
  kmajority.cpp
  kmeans_recognizer.cpp
  rrf.cpp)
target_link_libraries(amm_vpr PUBLIC amm::core PRIVATE faiss OpenMP::OpenMP_CXX ${CMAKE_DL_LIBS})
