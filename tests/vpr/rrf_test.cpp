// vpr/rrf.h: reciprocal-rank features.
#include "vpr/rrf.h"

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
#include "vpr/kmeans_recognizer.h"

using namespace amm;
using namespace amm::test;

TEST(VprRrf, ValuesAndOrder) {
  const Rrf f = make_rrf({5, 3, 9});
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f.entries[0], (RrfEntry{3, 2}));
  EXPECT_EQ(f.entries[1], (RrfEntry{5, 1}));
  EXPECT_EQ(f.entries[2], (RrfEntry{9, 3}));
  EXPECT_EQ(f.value(5), 1.0);
  EXPECT_EQ(f.value(3), 0.5);
  EXPECT_EQ(f.value(9), 1.0 / 3);
  EXPECT_EQ(f.value(4), 0.0);
  EXPECT_EQ(kRrfUnit, 5342931457063200LL);
  for (int r = 1; r <= kMaxRrfRank; ++r) EXPECT_EQ(kRrfUnit % r, 0) << r;
  EXPECT_TRUE(make_rrf({}).entries.empty());
}

TEST(VprRrf, L1ByHand) {
  const Rrf a = make_rrf({1, 2, 3});
  EXPECT_EQ(l1(a, a), 0.0);
  EXPECT_EQ(l1_units(a, a), 0);
  // Disjoint: the sum of both.
  const Rrf b = make_rrf({4, 5});
  EXPECT_EQ(l1_units(a, b), kRrfUnit + kRrfUnit / 2 + kRrfUnit / 3 + kRrfUnit + kRrfUnit / 2);
  EXPECT_DOUBLE_EQ(l1(a, b), 1 + 0.5 + 1.0 / 3 + 1 + 0.5);
  // Partial overlap: 1 and 2 swap ranks, 3 only in a, 4 only in c.
  const Rrf c = make_rrf({2, 1, 4});
  EXPECT_EQ(l1_units(a, c), kRrfUnit / 2 + kRrfUnit / 2 + kRrfUnit / 3 + kRrfUnit / 3);
  EXPECT_DOUBLE_EQ(l1(a, c), 5.0 / 3);
  EXPECT_EQ(l1_units(a, c), l1_units(c, a));
  // Against an empty feature: the feature's own sum.
  EXPECT_EQ(l1_units(a, make_rrf({})), kRrfUnit * 11 / 6);
  // T = 10 disjoint: 2 * H_10 = 7381/1260.
  std::vector<std::int32_t> x(10), y(10);
  std::iota(x.begin(), x.end(), 0);
  std::iota(y.begin(), y.end(), 100);
  EXPECT_EQ(l1_units(make_rrf(x), make_rrf(y)), kRrfUnit / 1260 * 7381);
  EXPECT_DOUBLE_EQ(l1(make_rrf(x), make_rrf(y)), 7381.0 / 1260);
}

TEST(VprRrf, ExactAtTheNnqlThreshold) {
  // Both lists share ranks 1, 4 and 5; ranks 2, 3 and 6 hold different classes:
  // L1 = 2 (1/2 + 1/3 + 1/6) = 2 exactly, which the unit form gets exactly.
  const Rrf a = make_rrf({0, 1, 2, 3, 4, 5});
  const Rrf b = make_rrf({0, 11, 12, 3, 4, 15});
  EXPECT_EQ(l1_units(a, b), 2 * kRrfUnit);
  EXPECT_EQ(l1(a, b), 2.0);
  // One rank-1 swap with an outsider: exactly 2 as well; one more difference: above.
  EXPECT_EQ(l1_units(make_rrf({7, 1, 2}), make_rrf({8, 1, 2})), 2 * kRrfUnit);
  EXPECT_GT(l1_units(make_rrf({7, 1, 2}), make_rrf({8, 2, 1})), 2 * kRrfUnit);
}

TEST(VprRrf, FromARecognizerAndErrors) {
  const auto codes = random_codes(200, 12);
  const KMeansPlaceRecognizer r(binary_classes(codes));
  std::vector<std::int32_t> top;
  r.top(codes[17], 10, top);
  const Rrf f = make_rrf(r, codes[17]);
  EXPECT_EQ(f, make_rrf(top));
  EXPECT_EQ(f.value(17), 1.0);  // the query is centre 17 itself
  EXPECT_EQ(make_rrf(r, codes[17], RrfDef{3}).size(), 3u);
  EXPECT_THROW(make_rrf(r, codes[17], RrfDef{0}), VprError);
  EXPECT_THROW(make_rrf(r, codes[17], RrfDef{41}), VprError);
  EXPECT_THROW(make_rrf({1, 2, 1}), VprError);
  EXPECT_THROW(make_rrf({-1}), VprError);
  EXPECT_THROW(make_rrf(std::vector<std::int32_t>(41, 0)), VprError);
}
