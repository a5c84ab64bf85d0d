// vpr/kmajority.h: assignment, the per-bit majority update and the reseed rule by hand.
#include "vpr/kmajority.h"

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

using namespace amm;
using namespace amm::test;

TEST(VprKMajority, AssignTiesAndChanges) {
  const std::vector<std::uint64_t> centres = {0b0110, 0b0011, 0b0101};
  const std::vector<std::uint64_t> x = {0b0111, 0b0001, 0b0110, 0b1000};
  std::vector<std::int32_t> cls(x.size(), -1);
  EXPECT_EQ(kmajority_assign(x, centres, cls, 1), 4u);
  // 0111: distance 1 to all three -> 0; 0001: 0011 and 0101 at 1 -> 1; 0110: itself;
  // 1000: 3 to all -> 0.
  EXPECT_EQ(cls, (std::vector<std::int32_t>{0, 1, 0, 0}));
  EXPECT_EQ(kmajority_assign(x, centres, cls, 1), 0u);
  // Many chunks: the same on two threads.
  const auto big = random_codes(5000, 3);
  const auto cs = random_codes(300, 4);
  std::vector<std::int32_t> a(big.size(), -1), b(big.size(), -1);
  EXPECT_EQ(kmajority_assign(big, cs, a, 1), big.size());
  EXPECT_EQ(kmajority_assign(big, cs, b, 2), big.size());
  EXPECT_EQ(a, b);
}

TEST(VprKMajority, UpdateIsPerBitMajorityWithTiesKeepingTheOldBit) {
  const std::vector<std::uint64_t> x = {0b01, 0b10, 0b11, 0b00, 0xf0, 0xf0, 0xf0, 0x70};
  const std::vector<std::int32_t> cls = {0, 0, 1, 1, 2, 2, 2, 2};
  std::vector<std::uint64_t> centres = {0b01, 0b10, 0x0, 0x1234};
  const auto sizes = kmajority_update(x, cls, centres);
  EXPECT_EQ(sizes, (std::vector<std::uint32_t>{2, 2, 4, 0}));
  EXPECT_EQ(centres[0], 0b01u);    // both bits tied 1:1 -> previous bits (01)
  EXPECT_EQ(centres[1], 0b10u);    // both bits tied 1:1 -> previous bits (10)
  EXPECT_EQ(centres[2], 0xf0u);    // bits 4-6: 4/4, bit 7: 3/4
  EXPECT_EQ(centres[3], 0x1234u);  // empty: unchanged
}

TEST(VprKMajority, ReseedRuleByHand) {
  // Updated centres: 0 = 0x1, 1 = 0xf0, 2 = 0xff00; 3..6 empty (old values kept if unfilled).
  std::vector<std::uint64_t> centres = {0x1, 0xf0, 0xff00, 0xaaaa, 0xbbbb, 0xcccc, 0xdddd};
  const std::vector<std::uint64_t> x = {0x0, 0x1, 0x7, 0xf0, 0xff0f, 0xf1};
  const std::vector<std::int32_t> cls = {0, 0, 0, 2, 2, 1};
  // Distances to own centre: 1, 0, 2, 12, 4, 1 -> candidate order 3, 4, 2, 0, 5 (then 1 at 0).
  const KMajorityReseed r = kmajority_reseed(x, cls, {3, 1, 2, 0, 0, 0, 0}, centres);
  // 3: x3 = 0xf0 is already centre 1 -> skipped; x4 (cluster 2 has 2 members) -> 0xff0f.
  // 4: x2 -> 0x7. 5: x0 -> 0x0 (cluster 0 keeps x1). 6: x5 is the last member of
  // cluster 1 -> skipped; x1 is at distance 0 -> no candidate: unfilled.
  EXPECT_EQ(centres, (std::vector<std::uint64_t>{0x1, 0xf0, 0xff00, 0xff0f, 0x7, 0x0, 0xdddd}));
  EXPECT_EQ(r.reseeded, 3);
  EXPECT_EQ(r.unfilled, 1);
  // No empty cluster: nothing changes.
  std::vector<std::uint64_t> same = {0x1, 0xf0};
  const KMajorityReseed none = kmajority_reseed({0x0, 0xf0}, {0, 1}, {1, 1}, same);
  EXPECT_EQ(same, (std::vector<std::uint64_t>{0x1, 0xf0}));
  EXPECT_EQ(none.reseeded + none.unfilled, 0);
}
