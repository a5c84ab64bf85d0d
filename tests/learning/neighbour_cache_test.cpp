#include "learning/neighbour_cache.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "core/rng.h"

using namespace amm;

namespace {

// A random RRF of the top 10 of 14 classes: nearby states are common at rho = 2.
NnqlState random_rrf_state(Rng& rng) {
  std::vector<std::int32_t> classes(14);
  std::iota(classes.begin(), classes.end(), 0);
  for (std::size_t i = classes.size() - 1; i > 0; --i) std::swap(classes[i], classes[rng.below(i + 1)]);
  classes.resize(10);
  NnqlState s;
  s.rrf = make_rrf(classes);
  return s;
}

// A code a few bits from one of 4 centres: radius 2 finds some, not all.
NnqlState random_code_state(Rng& rng) {
  static const std::uint64_t centres[4] = {0x0123456789abcdefULL, 0xfedcba9876543210ULL, 0xffff0000ffff0000ULL, 0};
  NnqlState s;
  s.code = centres[rng.below(4)];
  for (std::uint64_t flips = rng.below(4); flips > 0; --flips) s.code ^= 1ULL << rng.below(64);
  return s;
}

// Inserts and queries interleaved over 3 actions; every cached list must equal the
// memory's own radius query at that moment. Queries draw from a pool so states recur.
void expect_cache_equals_index(StateKind kind, double radius, const NeighbourCacheDef& def, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<ActionMemory> memories;
  for (int a = 0; a < 3; ++a) memories.emplace_back(kind, true);
  auto draw = [&] { return kind == StateKind::Rrf ? random_rrf_state(rng) : random_code_state(rng); };
  std::vector<NnqlState> pool;
  for (int i = 0; i < 40; ++i) pool.push_back(draw());
  NeighbourCache cache(kind, radius, def);
  std::vector<std::int32_t> expected;
  long nonempty = 0;
  for (int step = 0; step < 3000; ++step) {
    const int a = static_cast<int>(rng.below(3));
    ActionMemory& m = memories[static_cast<std::size_t>(a)];
    if (rng.bernoulli(0.3)) {
      m.insert(rng.bernoulli(0.5) ? pool[rng.below(pool.size())] : draw(), 0.0);
      continue;
    }
    const NnqlState& s = pool[rng.below(pool.size())];
    m.neighbours(s, radius, expected);
    const std::vector<std::int32_t>& got = cache.neighbours(m, a, s);
    ASSERT_EQ(got, expected) << "step " << step;
    nonempty += !expected.empty();
  }
  EXPECT_GT(cache.hits(), 100);
  EXPECT_GT(nonempty, 100);  // the comparison saw real neighbour lists
}

}  // namespace

TEST(NeighbourCache, RrfListsEqualTheIndex) { expect_cache_equals_index(StateKind::Rrf, 2.0, {}, 1); }

TEST(NeighbourCache, CodeListsEqualTheIndex) { expect_cache_equals_index(StateKind::Code, 2.0, {}, 2); }

TEST(NeighbourCache, RescansAndBudgetClearsStayExact) {
  NeighbourCacheDef def;
  def.rescan_after = 3;     // often asks the index afresh
  def.budget_bytes = 4096;  // often empties itself
  expect_cache_equals_index(StateKind::Rrf, 2.0, def, 3);
  expect_cache_equals_index(StateKind::Code, 1.0, def, 4);
}

TEST(NeighbourCache, ACopyStartsEmpty) {
  Rng rng(5);
  ActionMemory m(StateKind::Rrf, true);
  const NnqlState s = random_rrf_state(rng);
  m.insert(s, 1.0);
  NeighbourCache cache(StateKind::Rrf, 2.0);
  EXPECT_EQ(cache.neighbours(m, 0, s).size(), 1u);
  EXPECT_GT(cache.bytes(), 0u);
  const NeighbourCache copy(cache);
  EXPECT_EQ(copy.bytes(), 0u);
  EXPECT_EQ(copy.radius(), 2.0);
}
