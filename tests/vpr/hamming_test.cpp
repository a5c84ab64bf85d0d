// vpr/hamming.h: the popcount paths and the smallest-distance selection.
#include "vpr/hamming.h"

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

using namespace amm;
using namespace amm::test;

TEST(VprHamming, AllPopcountPathsAgree) {
  // 3001 codes: not a multiple of 8, so the AVX-512 tail is exercised too.
  for (const bool sparse : {false, true}) {
    const auto codes = sparse ? sparse_codes(3001, 1) : random_codes(3001, 1);
    auto queries = sparse ? sparse_codes(60, 2) : random_codes(60, 2);
    queries.push_back(codes[2999]);  // distance 0 in the tail
    queries.push_back(codes[9]);     // distance 0 in the second block
    for (const std::uint64_t q : queries) {
      std::vector<std::uint8_t> ref(codes.size());
      for (std::size_t j = 0; j < codes.size(); ++j) ref[j] = static_cast<std::uint8_t>(std::popcount(q ^ codes[j]));
      const auto first_min = std::min_element(ref.begin(), ref.end());
      for (const PopcountPath p : kPaths) {
        std::vector<std::uint8_t> got(codes.size());
        hamming_to_all(q, codes.data(), codes.size(), got.data(), p);
        ASSERT_EQ(got, ref) << popcount_path_name(p);
        const NearestCode n = nearest_code(q, codes.data(), codes.size(), p);
        ASSERT_EQ(n.distance, *first_min) << popcount_path_name(p);
        ASSERT_EQ(n.index, first_min - ref.begin()) << popcount_path_name(p);  // the first minimum
      }
    }
  }
  for (const PopcountPath p : kPaths) {
    // Short inputs (all tail) and empty input.
    const std::vector<std::uint64_t> few = {5, 4, 6};
    EXPECT_EQ(nearest_code(7, few.data(), few.size(), p).index, 0) << popcount_path_name(p);
    EXPECT_EQ(nearest_code(7, few.data(), 0, p).index, -1);
  }
  EXPECT_STRNE(popcount_path_name(best_popcount_path()), "");
  std::printf("popcount path on this CPU: %s\n", popcount_path_name(best_popcount_path()));
}

TEST(VprHamming, SmallestByDistanceEqualsSort) {
  Rng rng(4);
  for (int trial = 0; trial < 70; ++trial) {
    const std::size_t n = 1 + static_cast<std::size_t>(rng.below(trial < 30 ? 40 : 3000));
    // Narrow (many ties) or wide distance spreads, sometimes far from zero; the last
    // trials descend with the index (the most entries into the running buffer).
    const int lo = static_cast<int>(rng.below(40));
    const int span = 1 + static_cast<int>(rng.below(trial % 3 == 0 ? 3 : 25));
    std::vector<std::uint8_t> d(n);
    for (std::size_t j = 0; j < n; ++j)
      d[j] = trial >= 60 ? static_cast<std::uint8_t>(64 - j * 65 / n)
                         : static_cast<std::uint8_t>(
                               std::min(64, lo + static_cast<int>(rng.below(static_cast<std::uint64_t>(span)))));
    std::vector<double> dd(d.begin(), d.end());
    const auto expect = brute_rank(dd);
    for (const std::size_t t : {std::size_t{0}, std::size_t{1}, std::size_t{3}, std::size_t{10}, std::size_t{32},
                                std::size_t{33}, n, n + 4}) {
      std::vector<std::int32_t> out(std::min(t, n), -1);
      smallest_by_distance(d.data(), n, t, out.data());
      ASSERT_TRUE(std::equal(out.begin(), out.end(), expect.begin())) << "n=" << n << " t=" << t;
    }
  }
}

TEST(VprHamming, NearestTiesGoToSmallestIndex) {
  const std::vector<std::uint64_t> codes = {0b1100, 0b0011, 0b0101, 0b0011, 0b0000};
  for (const PopcountPath p : kPaths) {
    const NearestCode n = nearest_code(0b0001, codes.data(), codes.size(), p);
    EXPECT_EQ(n.index, 1);  // 0011, 0101, 0011 and 0000 are all at distance 1
    EXPECT_EQ(n.distance, 1);
    EXPECT_EQ(nearest_code(0b0011, codes.data(), codes.size(), p).index, 1);
    EXPECT_EQ(nearest_code(0, codes.data(), 0, p).index, -1);
  }
}
