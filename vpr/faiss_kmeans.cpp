#include "vpr/faiss_kmeans.h"

#include <dlfcn.h>
#include <faiss/Clustering.h>
#include <faiss/IndexFlat.h>
#include <omp.h>

#include <climits>
#include <exception>
#include <string>

#include "core/cancel.h"
#include "core/progress.h"
#include "vpr/error.h"
#include "vpr/place_classes.h"

namespace amm {

namespace {

// faiss links the system BLAS; when that is OpenBLAS its thread-count functions are
// found at run time (no link-time dependency on OpenBLAS itself).
using GetThreads = int (*)();
using SetThreads = void (*)(int);

GetThreads blas_get() { return reinterpret_cast<GetThreads>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads")); }
SetThreads blas_set() { return reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads")); }

// faiss's k-means time is the BLAS GEMM of its distance search, called from one thread;
// its own OpenMP loops (the argmin over each GEMM block, the centroid sums) run between
// GEMMs, while OpenBLAS's worker threads still busy-wait. On 2 cores, OpenMP threads on
// top of OpenBLAS threads fight for the cores (measured 1.6x slower, docs/VPR.md), so
// `threads` goes to OpenBLAS and faiss's OpenMP gets one thread.
class ThreadScope {
 public:
  explicit ThreadScope(int threads) : omp_(omp_get_max_threads()), blas_(openblas_threads()) {
    omp_set_num_threads(1);
    set_openblas_threads(threads);
  }
  ~ThreadScope() {
    omp_set_num_threads(omp_);
    if (blas_ > 0) set_openblas_threads(blas_);
  }
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;

 private:
  int omp_;
  int blas_;
};

}  // namespace

int openblas_threads() {
  const GetThreads get = blas_get();
  return get ? get() : -1;
}

bool set_openblas_threads(int threads) {
  const SetThreads set = blas_set();
  if (!set) return false;
  set(threads);
  return true;
}

std::vector<float> faiss_lloyd(const std::vector<float>& points, std::size_t n, std::vector<float> centroids, int k,
                               int iterations, int threads, std::int32_t seed, PlaceClassesStats& stats,
                               ProgressBar* progress) {
  constexpr int d = PlaceClasses::kDims;
  faiss::ClusteringParameters cp;
  cp.niter = 1;
  cp.nredo = 1;
  cp.verbose = false;
  cp.spherical = false;
  cp.int_centroids = false;
  cp.update_index = false;
  cp.frozen_centroids = false;
  cp.min_points_per_centroid = 1;        // we decide K; no "too few points" warning
  cp.max_points_per_centroid = INT_MAX;  // we subsample ourselves (max_descriptors)
  cp.seed = seed;
  const ThreadScope scope(threads);
  try {
    for (int it = 0; it < iterations; ++it) {
      throw_if_cancelled();
      faiss::Clustering clus(d, k, cp);
      clus.centroids = centroids;  // used as the initialization of this iteration
      faiss::IndexFlatL2 index(d);
      clus.train(static_cast<faiss::Index::idx_t>(n), points.data(), index);
      stats.iterations = it + 1;
      if (!clus.iteration_stats.empty()) stats.reseeded += clus.iteration_stats.back().nsplit;
      const bool same = clus.centroids == centroids;
      centroids = std::move(clus.centroids);
      if (same) {
        stats.converged = true;
        if (progress) progress->advance(static_cast<std::size_t>(iterations - it));
        break;
      }
      if (progress) progress->advance();
    }
  } catch (const Cancelled&) {
    throw;
  } catch (const std::exception& e) {
    throw VprError(std::string("faiss clustering failed: ") + e.what());
  }
  return centroids;
}

}  // namespace amm
