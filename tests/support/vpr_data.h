// Shared data of the vpr tests: descriptor sets with known structure, brute-force
// rankings, place classes built by hand or by the engines.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <map>
#include <numeric>
#include <utility>
#include <vector>

#include "core/rng.h"
#include "vpr/hamming.h"
#include "vpr/place_classes.h"
#include "vpr/place_recognizer.h"

namespace amm::test {

// Every popcount path of vpr/hamming.h.
inline constexpr PopcountPath kPaths[] = {PopcountPath::Portable, PopcountPath::Hardware, PopcountPath::Avx512};

inline std::uint64_t flip_bits(std::uint64_t code, int flips, Rng& rng) {
  // `flips` distinct bit positions.
  std::uint64_t mask = 0;
  while (std::popcount(mask) < flips) mask |= std::uint64_t{1} << rng.below(64);
  return code ^ mask;
}

struct Clustered {
  std::vector<std::uint64_t> centres;
  std::vector<std::uint64_t> codes;
  std::vector<int> label;
};

// `clusters` random centres at least 20 bits apart; `members` descriptors each within
// Hamming distance 3 of their centre.
inline Clustered make_clustered(int clusters, int members, std::uint64_t seed) {
  Rng rng(seed);
  Clustered c;
  while (static_cast<int>(c.centres.size()) < clusters) {
    const std::uint64_t x = rng.next_u64();
    bool ok = true;
    for (const std::uint64_t y : c.centres) ok &= std::popcount(x ^ y) >= 20;
    if (ok) c.centres.push_back(x);
  }
  for (int m = 0; m < members; ++m) {
    for (int k = 0; k < clusters; ++k) {
      c.codes.push_back(flip_bits(c.centres[static_cast<std::size_t>(k)], static_cast<int>(rng.below(4)), rng));
      c.label.push_back(k);
    }
  }
  return c;
}

inline std::vector<std::uint64_t> random_codes(std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<std::uint64_t> v(n);
  for (auto& x : v) x = rng.next_u64();
  return v;
}

// Codes with only a few bits set: many equal distances, so tie-breaking is exercised.
inline std::vector<std::uint64_t> sparse_codes(std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<std::uint64_t> v(n);
  for (auto& x : v) x = flip_bits(0, static_cast<int>(rng.below(4)), rng) & 0xffffull;
  return v;
}

// Brute force: all classes sorted by (distance, index).
inline std::vector<std::int32_t> brute_rank(const std::vector<double>& dist) {
  std::vector<std::int32_t> r(dist.size());
  std::iota(r.begin(), r.end(), 0);
  std::sort(r.begin(), r.end(), [&](std::int32_t a, std::int32_t b) {
    const double da = dist[static_cast<std::size_t>(a)], db = dist[static_cast<std::size_t>(b)];
    return da < db || (da == db && a < b);
  });
  return r;
}

inline std::vector<double> hamming_dists(std::uint64_t q, const std::vector<std::uint64_t>& codes) {
  std::vector<double> d;
  for (const std::uint64_t c : codes) d.push_back(std::popcount(q ^ c));
  return d;
}

inline PlaceClasses binary_classes(std::vector<std::uint64_t> codes) {
  PlaceClasses p;
  p.engine = PlaceEngine::KMajority;
  p.codes = std::move(codes);
  return p;
}

inline PlaceClasses float_classes(std::vector<float> centres) {
  PlaceClasses p;
  p.engine = PlaceEngine::Faiss;
  p.centres = std::move(centres);
  return p;
}

inline std::vector<float> random_float_centres(std::size_t k, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<float> v(k * 64);
  for (auto& x : v) x = static_cast<float>(rng.uniform());
  return v;
}

inline void expect_top_consistent(const PlaceRecognizer& r, std::uint64_t q, const std::vector<std::int32_t>& expect) {
  std::vector<std::int32_t> got;
  r.rank(q, got);
  ASSERT_EQ(got, expect);
  const int k = r.num_classes();
  for (const int t : {-3, 0, 1, 2, 5, 10, 17, 64, 65, 100, k - 1, k, k + 7}) {
    r.top(q, t, got);
    const std::size_t want = static_cast<std::size_t>(std::clamp(t, 0, k));
    ASSERT_EQ(got.size(), want) << "t=" << t;
    ASSERT_TRUE(std::equal(got.begin(), got.end(), expect.begin())) << "t=" << t;
  }
}

// Class-vs-label agreement: purity (each class votes its majority label) and whether
// the map label -> class is one to one.
inline double purity(const PlaceRecognizer& r, const Clustered& data) {
  std::map<std::pair<int, int>, int> cells;
  std::vector<std::int32_t> top;
  for (std::size_t i = 0; i < data.codes.size(); ++i) {
    r.top(data.codes[i], 1, top);
    ++cells[{top[0], data.label[i]}];
  }
  std::map<int, int> best;
  for (const auto& [key, n] : cells) best[key.first] = std::max(best[key.first], n);
  int sum = 0;
  for (const auto& [cls, n] : best) sum += n;
  return static_cast<double>(sum) / static_cast<double>(data.codes.size());
}

inline PlaceClasses build(const std::vector<std::uint64_t>& codes, PlaceEngine engine, int classes, std::uint64_t seed,
                          int threads = 1, PlaceClassesStats* stats = nullptr, int iterations = 20) {
  PlaceClassesDef def;
  def.engine = engine;
  def.classes = classes;
  def.iterations = iterations;
  Rng rng(seed);
  return build_place_classes(codes, def, rng, threads, stats);
}

}  // namespace amm::test
