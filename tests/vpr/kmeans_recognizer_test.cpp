// vpr/kmeans_recognizer.h: ranking and top-k against brute force, ties by index.
#include "vpr/kmeans_recognizer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numeric>
#include <string>

#include "core/atomic_file.h"
#include "core/rng.h"
#include "tests/support/vpr_data.h"
#include "vpr/place_classes.h"
#include "vpr/place_recognizer.h"

using namespace amm;
using namespace amm::test;

TEST(VprRanking, BinaryRankAndTopEqualBruteForce) {
  for (const bool sparse : {false, true}) {
    const auto codes = sparse ? sparse_codes(997, 3) : random_codes(997, 3);
    const auto queries = sparse ? sparse_codes(40, 4) : random_codes(40, 4);
    for (const PopcountPath p : kPaths) {
      const KMeansPlaceRecognizer r(binary_classes(codes), p);
      ASSERT_EQ(r.num_classes(), 997);
      for (const std::uint64_t q : queries) {
        const auto expect = brute_rank(hamming_dists(q, codes));
        expect_top_consistent(r, q, expect);
        for (int c = 0; c < 997; c += 97)
          ASSERT_EQ(r.distance(q, c), std::popcount(q ^ codes[static_cast<std::size_t>(c)]));
      }
    }
  }
}

TEST(VprRanking, BinaryTiesByIndex) {
  const std::uint64_t a = 0xf0f0, b = 0x0f0f;
  const KMeansPlaceRecognizer r(binary_classes({a, a, b, a, b}));
  std::vector<std::int32_t> got;
  r.rank(a, got);
  EXPECT_EQ(got, (std::vector<std::int32_t>{0, 1, 3, 2, 4}));
  r.top(b, 3, got);
  EXPECT_EQ(got, (std::vector<std::int32_t>{2, 4, 0}));
  r.top(0, 5, got);  // all at distance 8
  EXPECT_EQ(got, (std::vector<std::int32_t>{0, 1, 2, 3, 4}));
}

TEST(VprRanking, FloatRankAndTopEqualBruteForce) {
  const std::size_t k = 1500;
  const auto centres = random_float_centres(k, 5);
  const KMeansPlaceRecognizer r(float_classes(centres));
  ASSERT_FALSE(r.binary());
  for (const std::uint64_t q : random_codes(25, 6)) {
    std::vector<double> d(k);
    for (std::size_t c = 0; c < k; ++c) {
      d[c] = r.distance(q, static_cast<int>(c));
      // The documented formula is |q - centre|^2 up to float rounding.
      double l2 = 0;
      for (int i = 0; i < 64; ++i) {
        const double diff = static_cast<double>((q >> i) & 1u) - centres[c * 64 + static_cast<std::size_t>(i)];
        l2 += diff * diff;
      }
      ASSERT_NEAR(d[c], l2, 1e-4);
    }
    expect_top_consistent(r, q, brute_rank(d));
  }
}

TEST(VprRanking, FloatCentresThatAreCodesRankLikeHamming) {
  // 0/1 float centres: the float formula is exact (integer-valued), so the ranking must
  // equal the Hamming ranking of the same codes, ties by index included.
  const auto codes = sparse_codes(600, 7);
  std::vector<float> centres;
  for (const std::uint64_t c : codes)
    for (int i = 0; i < 64; ++i) centres.push_back(static_cast<float>((c >> i) & 1u));
  const KMeansPlaceRecognizer fr(float_classes(centres));
  const KMeansPlaceRecognizer br(binary_classes(codes));
  for (const std::uint64_t q : sparse_codes(30, 8)) {
    std::vector<std::int32_t> a, b;
    fr.rank(q, a);
    br.rank(q, b);
    ASSERT_EQ(a, b);
    fr.top(q, 10, a);
    br.top(q, 10, b);
    ASSERT_EQ(a, b);
    for (int c = 0; c < 600; c += 31) ASSERT_EQ(fr.distance(q, c), br.distance(q, c));
  }
}

TEST(VprRanking, DefaultTopIsAPrefixOfRank) {
  // A recognizer that only implements rank(): the interface's top() must truncate it.
  struct Reverse : PlaceRecognizer {
    int num_classes() const override { return 6; }
    void rank(std::uint64_t, std::vector<std::int32_t>& r) const override { r = {5, 4, 3, 2, 1, 0}; }
  } rev;
  std::vector<std::int32_t> out = {9, 9};
  rev.top(0, 3, out);
  EXPECT_EQ(out, (std::vector<std::int32_t>{5, 4, 3}));
  rev.top(0, 0, out);
  EXPECT_TRUE(out.empty());
  rev.top(0, 99, out);
  EXPECT_EQ(out.size(), 6u);
}

TEST(VprRanking, MalformedClassesAreRejected) {
  EXPECT_THROW(KMeansPlaceRecognizer(binary_classes({})), VprError);
  EXPECT_THROW(KMeansPlaceRecognizer(float_classes(std::vector<float>(63, 0.f))), VprError);
  EXPECT_THROW(KMeansPlaceRecognizer(float_classes(std::vector<float>(64, NAN))), VprError);
  PlaceClasses both = binary_classes({1});
  both.centres.assign(64, 0.f);
  EXPECT_THROW(KMeansPlaceRecognizer{both}, VprError);
}
