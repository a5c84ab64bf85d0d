#include <gtest/gtest.h>

#include <algorithm>

#include "agent/state_index.h"
#include "core/rng.h"

using namespace amm;

namespace {

std::uint64_t flip_bits(std::uint64_t c, int k, Rng& rng) {
  for (int i = 0; i < k; ++i) c ^= 1ULL << rng.below(64);
  return c;
}

// RRF of a ranking perturbed from a base: a few swaps, over `classes` classes.
Rrf random_rrf(const std::vector<std::int32_t>& base, int top, int swaps, Rng& rng) {
  std::vector<std::int32_t> r = base;
  for (int s = 0; s < swaps; ++s) std::swap(r[rng.below(r.size())], r[rng.below(r.size())]);
  r.resize(static_cast<std::size_t>(top));
  return make_rrf(r);
}

}  // namespace

TEST(CodeIndex, MultiIndexEqualsBruteForce) {
  Rng rng(1);
  BruteForceCodeIndex brute;
  MultiIndexCodeIndex mih;
  std::vector<std::uint64_t> bases;
  for (int i = 0; i < 40; ++i) bases.push_back(rng.next_u64());
  bases.push_back(0);  // the empty-map code
  for (int i = 0; i < 3000; ++i) {
    const std::uint64_t c = flip_bits(bases[rng.below(bases.size())], static_cast<int>(rng.below(4)), rng);
    ASSERT_EQ(brute.add(c), mih.add(c));
  }
  std::vector<std::int32_t> a, b;
  long total = 0;
  for (int q = 0; q < 600; ++q) {
    const std::uint64_t c = q % 10 == 0 ? rng.next_u64() : flip_bits(bases[rng.below(bases.size())], static_cast<int>(rng.below(4)), rng);
    for (int radius = 0; radius <= 3; ++radius) {
      brute.query(c, radius, a);
      mih.query(c, radius, b);
      ASSERT_EQ(a, b) << "query " << q << " radius " << radius;
      total += static_cast<long>(a.size());
    }
  }
  EXPECT_GT(total, 10000) << "the data must give non-empty results";
  mih.query(rng.next_u64(), 0, b);
  EXPECT_TRUE(b.empty());
}

TEST(CodeIndex, EmptyIndexAndDuplicates) {
  MultiIndexCodeIndex mih;
  std::vector<std::int32_t> out{7};
  mih.query(5, 2, out);
  EXPECT_TRUE(out.empty());
  mih.add(5);
  mih.add(5);
  mih.add(5 ^ 3);
  mih.query(5, 0, out);
  EXPECT_EQ(out, (std::vector<std::int32_t>{0, 1}));
  mih.query(5, 2, out);
  EXPECT_EQ(out, (std::vector<std::int32_t>{0, 1, 2}));
  EXPECT_EQ(mih.state(2), 5u ^ 3u);
}

TEST(RrfIndex, InvertedEqualsBruteForce) {
  Rng rng(2);
  const int classes = 60;
  std::vector<std::vector<std::int32_t>> bases;
  for (int b = 0; b < 8; ++b) {
    std::vector<std::int32_t> r(classes);
    for (int i = 0; i < classes; ++i) r[i] = i;
    for (int i = classes - 1; i > 0; --i) std::swap(r[i], r[rng.below(static_cast<std::uint64_t>(i) + 1)]);
    bases.push_back(r);
  }
  BruteForceRrfIndex brute;
  InvertedRrfIndex inv;
  for (int i = 0; i < 2000; ++i) {
    const int top = i % 50 == 0 ? 1 + static_cast<int>(rng.below(3)) : 10;  // some short (light) RRFs
    const Rrf r = random_rrf(bases[rng.below(bases.size())], top, static_cast<int>(rng.below(4)), rng);
    ASSERT_EQ(brute.add(r), inv.add(r));
  }
  std::vector<std::int32_t> a, b;
  long total = 0;
  for (int q = 0; q < 400; ++q) {
    const int top = q % 20 == 0 ? 1 : 10;
    const Rrf r = random_rrf(bases[rng.below(bases.size())], top, static_cast<int>(rng.below(4)), rng);
    for (const double radius : {0.0, 0.5, 1.0, 2.0, 3.0}) {
      const auto units = static_cast<std::int64_t>(radius * kRrfUnit);
      brute.query(r, units, a);
      inv.query(r, units, b);
      ASSERT_EQ(a, b) << "query " << q << " radius " << radius;
      total += static_cast<long>(a.size());
    }
  }
  EXPECT_GT(total, 5000);
}

TEST(RrfIndex, HandCase) {
  InvertedRrfIndex inv;
  inv.add(make_rrf({1, 2, 3}));  // mass 1 + 1/2 + 1/3
  inv.add(make_rrf({2, 1, 3}));  // swap of ranks 1, 2: L1 = 1/2 + 1/2 = 1
  inv.add(make_rrf({7, 8, 9}));  // disjoint: L1 = 2 * 11/6
  std::vector<std::int32_t> out;
  inv.query(make_rrf({1, 2, 3}), 0, out);
  EXPECT_EQ(out, (std::vector<std::int32_t>{0}));
  inv.query(make_rrf({1, 2, 3}), kRrfUnit, out);
  EXPECT_EQ(out, (std::vector<std::int32_t>{0, 1}));
  inv.query(make_rrf({1, 2, 3}), 4 * kRrfUnit, out);
  EXPECT_EQ(out, (std::vector<std::int32_t>{0, 1, 2}));
  EXPECT_EQ(rrf_mass_units(make_rrf({1, 2, 3})), kRrfUnit + kRrfUnit / 2 + kRrfUnit / 3);
}
