// Internal: Lloyd iterations by faiss::Clustering (kept out of the public headers so
// that faiss's headers are compiled in one file only).
//
// Promise: runs up to `iterations` faiss::Clustering iterations (one train() call each,
// starting from the previous centroids, so progress and Ctrl-C are checked between
// iterations) on n points of 64 floats from the given initial centroids, with OpenBLAS
// set to `threads` threads and faiss's OpenMP loops to 1 thread for the duration
// (restored after; see faiss_kmeans.cpp for why).
// Stops early when an iteration leaves the centroids bit-for-bit unchanged.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace amm {

class ProgressBar;
struct PlaceClassesStats;

std::vector<float> faiss_lloyd(const std::vector<float>& points, std::size_t n, std::vector<float> centroids, int k,
                               int iterations, int threads, std::int32_t seed, PlaceClassesStats& stats,
                               ProgressBar* progress);

// Number of OpenBLAS threads (-1 when the BLAS in use is not OpenBLAS); for benchmarks.
int openblas_threads();
// Sets OpenBLAS's thread count when the BLAS in use is OpenBLAS; returns whether it did.
bool set_openblas_threads(int threads);

}  // namespace amm
