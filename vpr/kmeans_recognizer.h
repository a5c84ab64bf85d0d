// The k-means VPR model: classes ranked by the distance of the query to each centre.
//
// Promise: rank() orders all classes by (distance(q, c), c) ascending; top(q, t) is the
// first min(t, K) entries of that order, computed in O(K) without sorting everything.
//   kmajority centres: distance = Hamming distance (popcount of q XOR code). top() counts
//     the classes per distance level from the nearest up until t are covered and collects
//     them in one pass (smallest_by_distance, exact); rank() is a counting sort over 0..64.
//   faiss centres: distance = squared L2 between q as a 0/1 vector and the float centre,
//     evaluated in float as  base[c] + sum over the set bits i of q, ascending, of
//     w[i][c]  with w[i][c] = 1 - 2 centre[c][i] and base[c] = sum_i centre[c][i]^2
//     (accumulated in double, rounded to float); this equals |q - centre|^2 up to float
//     rounding and only adds, so every code path gives the same bits.
// rank() and top() are const and thread-safe (per-thread scratch).
#pragma once

#include <cstdint>
#include <vector>

#include "vpr/hamming.h"
#include "vpr/place_classes.h"
#include "vpr/place_recognizer.h"

namespace amm {

class KMeansPlaceRecognizer final : public PlaceRecognizer {
 public:
  // Throws VprError when the classes are malformed. `path` picks the popcount kernel
  // (for tests and benchmarks; results are the same).
  explicit KMeansPlaceRecognizer(PlaceClasses classes, PopcountPath path = best_popcount_path());

  int num_classes() const override { return k_; }
  void rank(std::uint64_t query, std::vector<std::int32_t>& ranking) const override;
  void top(std::uint64_t query, int t, std::vector<std::int32_t>& out) const override;

  // The distance rank() sorts by (Hamming as an integer value, or the float formula above).
  double distance(std::uint64_t query, int cls) const;
  const PlaceClasses& classes() const { return classes_; }
  bool binary() const { return classes_.engine == PlaceEngine::KMajority; }

 private:
  void hamming_all(std::uint64_t query, std::vector<std::uint8_t>& d) const;
  void float_all(std::uint64_t query, std::vector<float>& d) const;

  PlaceClasses classes_;
  PopcountPath path_;
  int k_ = 0;
  std::vector<float> w_;     // 64 x K, transposed: w_[i * K + c] = 1 - 2 centre[c][i]
  std::vector<float> base_;  // K
};

}  // namespace amm
