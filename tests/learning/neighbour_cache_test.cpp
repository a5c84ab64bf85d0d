#include "learning/neighbour_cache.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <stdexcept>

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

namespace {

// A training-like stream over a Q memory of 8 actions: a step marks a random set of
// executable actions, prepares the lists of its state, and asks each of those actions,
// then inserts into one. Every list must equal the action's own radius query, with the
// distinct-state index on (def.shared_index) or off.
void expect_prepared_lists_equal_the_index(const NeighbourCacheDef& def, std::uint64_t seed) {
  Rng rng(seed);
  QMemory memory(StateKind::Rrf, 8, true);
  std::vector<NnqlState> pool;
  for (int i = 0; i < 60; ++i) pool.push_back(random_rrf_state(rng));
  NeighbourCache cache(StateKind::Rrf, 2.0, def);
  std::vector<std::uint8_t> exec(8);
  std::vector<std::int32_t> expected;
  long nonempty = 0;
  for (int step = 0; step < 2000; ++step) {
    const NnqlState s = rng.bernoulli(0.8) ? pool[rng.below(pool.size())] : random_rrf_state(rng);
    for (auto& e : exec) e = rng.bernoulli(0.4) ? 1 : 0;
    cache.prepare(memory, s, exec);
    for (int a = 0; a < 8; ++a) {
      if (!exec[static_cast<std::size_t>(a)]) continue;
      memory.action(a).neighbours(s, 2.0, expected);
      ASSERT_EQ(cache.neighbours(memory.action(a), a, s), expected) << "step " << step << " action " << a;
      nonempty += !expected.empty();
    }
    ActionMemory& m = memory.action(static_cast<int>(rng.below(8)));
    if (!m.contains(s)) m.insert(s, 0.0);
  }
  EXPECT_GT(nonempty, 1000);  // the comparison saw real neighbour lists
  EXPECT_GT(cache.hits(), 1000);
  if (def.shared_index) {
    EXPECT_GT(cache.shared_queries(), 50);
    // The index took in the items up to the last shared query, and shares states.
    EXPECT_GT(cache.distinct_states().items(), memory.items() / 2);
    EXPECT_LE(cache.distinct_states().items(), memory.items());
    EXPECT_LT(cache.distinct_states().states(), cache.distinct_states().items());
  } else {
    EXPECT_EQ(cache.shared_queries(), 0);
    EXPECT_EQ(cache.distinct_states().items(), 0u);
  }
}

}  // namespace

TEST(NeighbourCache, PreparedListsEqualTheIndex) {
  expect_prepared_lists_equal_the_index({}, 6);
  NeighbourCacheDef reference;
  reference.shared_index = false;
  expect_prepared_lists_equal_the_index(reference, 6);
}

TEST(NeighbourCache, PreparedListsStayExactThroughRescansAndBudgetClears) {
  NeighbourCacheDef def;
  def.rescan_after = 3;     // stale lists are common, and ride along with shared queries
  def.budget_bytes = 4096;  // the lists are often dropped (the distinct-state index is kept)
  expect_prepared_lists_equal_the_index(def, 7);
}

// prepare() does nothing for code states, brute-force memories or a disabled cache: the
// lists then come from each action's own index.
TEST(NeighbourCache, PrepareOnlyWhereTheSharedIndexApplies) {
  Rng rng(8);
  const NnqlState s = random_rrf_state(rng);
  const std::vector<std::uint8_t> exec{1, 1};
  QMemory brute(StateKind::Rrf, 2, false);
  brute.action(0).insert(s, 0.0);
  NeighbourCache cache(StateKind::Rrf, 2.0);
  cache.prepare(brute, s, exec);
  EXPECT_EQ(cache.shared_queries(), 0);
  EXPECT_EQ(cache.neighbours(brute.action(0), 0, s).size(), 1u);
  NeighbourCacheDef off;
  off.enabled = false;
  QMemory fast(StateKind::Rrf, 2, true);
  fast.action(1).insert(s, 0.0);
  NeighbourCache disabled(StateKind::Rrf, 2.0, off);
  disabled.prepare(fast, s, exec);
  EXPECT_EQ(disabled.shared_queries(), 0);
  EXPECT_EQ(disabled.neighbours(fast.action(1), 1, s).size(), 1u);
  QMemory codes(StateKind::Code, 2, true);
  NeighbourCache code_cache(StateKind::Code, 2.0);
  code_cache.prepare(codes, random_code_state(rng), exec);
  EXPECT_EQ(code_cache.shared_queries(), 0);
  NeighbourCache shared(StateKind::Rrf, 2.0);
  EXPECT_THROW(shared.prepare(fast, s, {1}), std::invalid_argument);  // a flag per action
  shared.prepare(fast, s, exec);
  EXPECT_EQ(shared.shared_queries(), 1);
  shared.prepare(fast, s, exec);  // every list known: nothing to ask
  EXPECT_EQ(shared.shared_queries(), 1);
  EXPECT_GT(shared.bytes(), shared.list_bytes());  // the distinct-state index is counted
  shared.clear();
  EXPECT_EQ(shared.bytes(), 0u);
}
