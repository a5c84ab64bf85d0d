#include "learning/distinct_state_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "core/rng.h"

using namespace amm;

namespace {

// States shaped like training's: the top 10 of 50 place classes, rankings a few swaps
// from one of a few base rankings (so neighbourhoods at rho = 2 are wide), drawn from a
// pool so that they recur, within one action and across actions.
struct StatePool {
  std::vector<std::vector<std::int32_t>> bases;
  std::vector<Rrf> pool;
  StatePool(Rng& rng, int classes, int bases_count, int pool_size) {
    for (int b = 0; b < bases_count; ++b) {
      std::vector<std::int32_t> r(static_cast<std::size_t>(classes));
      std::iota(r.begin(), r.end(), 0);
      for (std::size_t i = r.size() - 1; i > 0; --i) std::swap(r[i], r[rng.below(i + 1)]);
      bases.push_back(r);
    }
    for (int i = 0; i < pool_size; ++i) pool.push_back(fresh(rng));
  }
  Rrf fresh(Rng& rng) const {
    std::vector<std::int32_t> r = bases[rng.below(bases.size())];
    for (std::uint64_t s = rng.below(6); s > 0; --s) {  // swaps mostly near the top
      const std::size_t i = rng.below(12), j = rng.below(r.size());
      std::swap(r[i], r[j]);
    }
    r.resize(10);
    return make_rrf(r);
  }
  Rrf draw(Rng& rng) const { return rng.bernoulli(0.7) ? pool[rng.below(pool.size())] : fresh(rng); }
};

NnqlState state(const Rrf& rrf) {
  NnqlState s;
  s.rrf = rrf;
  return s;
}

// The ids of items of m within radius_units of s by a linear scan.
std::vector<std::int32_t> scan(const ActionMemory& m, const Rrf& s, std::int64_t radius_units) {
  std::vector<std::int32_t> out;
  for (std::size_t id = 0; id < m.size(); ++id) {
    if (l1_units(m.rrfs()->state(static_cast<std::int32_t>(id)), s) <= radius_units) {
      out.push_back(static_cast<std::int32_t>(id));
    }
  }
  return out;
}

// One distinct-state query against every action's own index and a linear scan.
void expect_query_equals_per_action(DistinctStateIndex& index, const QMemory& memory, const Rrf& s,
                                    std::int64_t radius_units, long* found = nullptr) {
  std::vector<std::vector<std::int32_t>> got;
  index.query(memory, s, radius_units, got);
  ASSERT_EQ(got.size(), static_cast<std::size_t>(memory.actions()));
  std::vector<std::int32_t> own;
  for (int a = 0; a < memory.actions(); ++a) {
    memory.action(a).rrfs()->query(s, radius_units, own);
    ASSERT_EQ(got[static_cast<std::size_t>(a)], own) << "action " << a << " radius " << radius_units;
    ASSERT_EQ(own, scan(memory.action(a), s, radius_units)) << "action " << a;
    if (found) *found += static_cast<long>(own.size());
  }
}

// The L1 distances (units) from s to a sample of the memory's items: radii that lie
// exactly on an item.
std::vector<std::int64_t> distances_to_items(const QMemory& memory, const Rrf& s, Rng& rng, int count) {
  std::vector<std::int64_t> d;
  for (int k = 0; k < count; ++k) {
    const int a = static_cast<int>(rng.below(static_cast<std::uint64_t>(memory.actions())));
    const ActionMemory& m = memory.action(a);
    if (m.size() == 0) continue;
    d.push_back(l1_units(m.rrfs()->state(static_cast<std::int32_t>(rng.below(m.size()))), s));
  }
  return d;
}

}  // namespace

// Inserts and queries interleaved over 24 actions, as training does: states recur within
// and across actions, some actions stay empty for long, and every query is checked
// against each action's own index and a linear scan at radius 2 and at radii equal to
// distances that occur, one unit either side.
TEST(DistinctStateIndex, EqualsThePerActionQueriesWhileMemoriesGrow) {
  Rng rng(1);
  const StatePool states(rng, 50, 3, 300);
  QMemory memory(StateKind::Rrf, 24, true);
  DistinctStateIndex index;
  const std::int64_t rho = rrf_radius_units(2.0);
  long found = 0, queries = 0;
  for (int step = 0; step < 2500; ++step) {
    // Actions 20..23 stay empty for the first half.
    const int a = static_cast<int>(rng.below(step < 1250 ? 20 : 24));
    const Rrf s = states.draw(rng);
    if (rng.bernoulli(0.6)) {
      ActionMemory& m = memory.action(a);
      if (!m.contains(state(s)) || rng.bernoulli(0.05)) m.insert(state(s), 0.0);  // a few duplicates in one action
      continue;
    }
    ++queries;
    expect_query_equals_per_action(index, memory, s, rho, &found);
    if (step % 25 == 0) {
      for (const std::int64_t d : distances_to_items(memory, s, rng, 4)) {
        for (const std::int64_t r : {d - 1, d, d + 1}) expect_query_equals_per_action(index, memory, s, r);
      }
    }
  }
  EXPECT_EQ(index.items(), memory.items());
  EXPECT_LT(index.states(), memory.items() * 9 / 10) << "the data must share states across actions";
  EXPECT_GT(found, queries * 20) << "the data must give wide neighbourhoods";
  for (int a = 20; a < 24; ++a) EXPECT_GT(memory.action(a).size(), 0u);
}

// Empty memories, one empty action among others, a radius of 0 (identical states only),
// a negative radius, a radius wider than every distance, and states that are not ranks
// 1..k (make_rrf never gives them; the index scans them).
TEST(DistinctStateIndex, EmptyMemoriesExactRadiiAndIrregularStates) {
  Rng rng(2);
  const StatePool states(rng, 50, 2, 60);
  QMemory memory(StateKind::Rrf, 5, true);
  DistinctStateIndex index;
  std::vector<std::vector<std::int32_t>> got{{7}, {8}};
  index.query(memory, states.pool[0], rrf_radius_units(2.0), got);
  ASSERT_EQ(got.size(), 5u);
  for (const auto& ids : got) EXPECT_TRUE(ids.empty());
  EXPECT_EQ(index.states(), 0u);

  Rrf irregular;
  irregular.entries = {{3, 2}, {9, 5}};  // ranks 2 and 5 only
  for (int i = 0; i < 200; ++i) {
    const int a = static_cast<int>(rng.below(4));  // action 4 stays empty
    memory.action(a).insert(state(i % 40 == 0 ? irregular : states.draw(rng)), 0.0);
  }
  for (const Rrf& s : {states.pool[0], states.pool[1], states.fresh(rng), irregular}) {
    for (const std::int64_t r : {std::int64_t{-1}, std::int64_t{0}, rrf_radius_units(2.0), rrf_radius_units(64.0)}) {
      expect_query_equals_per_action(index, memory, s, r);
    }
    for (const std::int64_t d : distances_to_items(memory, s, rng, 20)) {
      for (const std::int64_t r : {d - 1, d, d + 1}) expect_query_equals_per_action(index, memory, s, r);
    }
  }
  index.query(memory, states.pool[0], rrf_radius_units(64.0), got);
  EXPECT_TRUE(got[4].empty());
  for (int a = 0; a < 4; ++a) EXPECT_EQ(got[static_cast<std::size_t>(a)].size(), memory.action(a).size());
}

// A state held twice by one action and by several actions is one distinct state with a
// holder per item; every holder comes back, in each action's id order.
TEST(DistinctStateIndex, OneStateManyHolders) {
  Rng rng(3);
  const StatePool states(rng, 14, 1, 10);
  QMemory memory(StateKind::Rrf, 3, true);
  const Rrf& s = states.pool[0];
  const Rrf far = make_rrf({13, 12, 11, 10, 9, 8, 7, 6, 5, 4});
  memory.action(2).insert(state(far), 0.0);
  memory.action(2).insert(state(s), 0.0);  // id 1 of action 2, met before action 0's
  memory.action(0).insert(state(far), 0.0);
  memory.action(0).insert(state(s), 0.0);
  memory.action(0).insert(state(s), 0.0);
  DistinctStateIndex index;
  std::vector<std::vector<std::int32_t>> got;
  index.query(memory, s, 0, got);
  EXPECT_EQ(index.states(), 2u);
  EXPECT_EQ(index.items(), 5u);
  EXPECT_EQ(got[0], (std::vector<std::int32_t>{1, 2}));
  EXPECT_TRUE(got[1].empty());
  EXPECT_EQ(got[2], (std::vector<std::int32_t>{1}));
  // Appended after the query: the next query takes them in.
  memory.action(1).insert(state(s), 0.0);
  memory.action(2).insert(state(s), 0.0);
  index.query(memory, s, 0, got);
  EXPECT_EQ(got[1], (std::vector<std::int32_t>{0}));
  EXPECT_EQ(got[2], (std::vector<std::int32_t>{1, 2}));
  EXPECT_EQ(index.states(), 2u);
  index.query(memory, far, rrf_radius_units(64.0), got);  // everything, ascending per action
  EXPECT_EQ(got[0], (std::vector<std::int32_t>{0, 1, 2}));
  EXPECT_EQ(got[2], (std::vector<std::int32_t>{0, 1, 2}));
}

// Another memory, or one with fewer items than were taken in, starts the index again;
// a copy starts empty and catches up; code memories are refused.
TEST(DistinctStateIndex, FollowsTheMemoryItIsAskedWith) {
  Rng rng(4);
  const StatePool states(rng, 50, 2, 50);
  QMemory first(StateKind::Rrf, 4, true);
  std::optional<QMemory> second(std::in_place, StateKind::Rrf, 4, true);
  for (int i = 0; i < 150; ++i) first.action(static_cast<int>(rng.below(4))).insert(state(states.draw(rng)), 0.0);
  for (int i = 0; i < 40; ++i) second->action(static_cast<int>(rng.below(4))).insert(state(states.draw(rng)), 0.0);
  DistinctStateIndex index;
  const std::int64_t rho = rrf_radius_units(2.0);
  expect_query_equals_per_action(index, first, states.pool[0], rho);
  EXPECT_EQ(index.items(), first.items());
  expect_query_equals_per_action(index, *second, states.pool[0], rho);
  EXPECT_EQ(index.items(), second->items());
  const DistinctStateIndex copy(index);
  EXPECT_EQ(copy.items(), 0u);
  EXPECT_LT(copy.bytes(), index.bytes());
  DistinctStateIndex caught_up(copy);
  expect_query_equals_per_action(caught_up, *second, states.pool[1], rho);
  EXPECT_EQ(caught_up.items(), second->items());
  // A memory built again in the same place, with fewer items than were taken in.
  const QMemory* place = &*second;
  second.emplace(StateKind::Rrf, 4, true);
  ASSERT_EQ(place, &*second);
  for (int i = 0; i < 10; ++i) second->action(static_cast<int>(rng.below(4))).insert(state(states.draw(rng)), 0.0);
  expect_query_equals_per_action(index, *second, states.pool[2], rho);
  EXPECT_EQ(index.items(), 10u);
  index.clear();
  EXPECT_EQ(index.items(), 0u);
  EXPECT_EQ(index.states(), 0u);
  QMemory codes(StateKind::Code, 2, true);
  std::vector<std::vector<std::int32_t>> got;
  EXPECT_THROW(index.query(codes, states.pool[0], rho, got), std::invalid_argument);
}
