#include "learning/state_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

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
    const std::uint64_t c =
        q % 10 == 0 ? rng.next_u64() : flip_bits(bases[rng.below(bases.size())], static_cast<int>(rng.below(4)), rng);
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
  ClassListRrfIndex lists;
  for (int i = 0; i < 2000; ++i) {
    const int top = i % 50 == 0 ? 1 + static_cast<int>(rng.below(3)) : 10;  // some short (light) RRFs
    const Rrf r = random_rrf(bases[rng.below(bases.size())], top, static_cast<int>(rng.below(4)), rng);
    const std::int32_t id = brute.add(r);
    ASSERT_EQ(id, inv.add(r));
    ASSERT_EQ(id, lists.add(r));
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
      lists.query(r, units, b);
      ASSERT_EQ(a, b) << "class lists, query " << q << " radius " << radius;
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

namespace {

// Brute force over every partial matching (small sizes): the largest sum of
// kRrfUnit / max(j, r) over pairs not visited.
std::int64_t best_matching_brute(int kq, int k, const std::vector<unsigned char>& visited, int j, std::uint32_t used) {
  if (j > kq) return 0;
  std::int64_t best = best_matching_brute(kq, k, visited, j + 1, used);  // j unmatched
  for (int r = 1; r <= k; ++r) {
    if (used & (1u << r) || visited[static_cast<std::size_t>((j - 1) * k + (r - 1))]) continue;
    best = std::max(best, kRrfUnit / std::max(j, r) + best_matching_brute(kq, k, visited, j + 1, used | (1u << r)));
  }
  return best;
}

// An RRF of ranks 1..k from class ids by rank.
Rrf by_rank(const std::vector<std::int32_t>& classes) { return make_rrf(classes); }

}  // namespace

TEST(RrfIndex, MatchingBoundEqualsBruteForce) {
  Rng rng(9);
  for (int t = 0; t < 300; ++t) {
    const int kq = static_cast<int>(rng.below(7)), k = static_cast<int>(rng.below(7));
    std::vector<unsigned char> visited(static_cast<std::size_t>(kq * k));
    const double density = rng.uniform();
    for (auto& v : visited) v = rng.bernoulli(density);
    ASSERT_EQ(rrf_matching_bound(kq, k, visited), best_matching_brute(kq, k, visited, 1, 0))
        << "kq " << kq << " k " << k;
  }
}

// The plan's proof, checked from the other side: an item built to share the query's
// classes along the best matching that avoids the plan is outside the radius, and the
// plan is minimal in the sense the greedy promises (dropping any one pair breaks it).
TEST(RrfIndex, VisitPlansAreSoundAndTight) {
  for (int kq : {1, 3, 10, 12}) {
    for (int k : {1, 5, 10}) {
      for (double radius : {0.0, 0.5, 1.0, 2.0, 3.0, 5.0}) {
        const auto units = static_cast<std::int64_t>(radius * kRrfUnit);
        const RrfVisitPlan plan = plan_rrf_visits(kq, k, units);
        std::int64_t mq = 0, mk = 0;
        for (int j = 1; j <= kq; ++j) mq += kRrfUnit / j;
        for (int r = 1; r <= k; ++r) mk += kRrfUnit / r;
        if (plan.scan_all) {
          EXPECT_LE(mq + mk, units);
          continue;
        }
        EXPECT_GT(mq + mk - 2 * plan.bound_units, units) << kq << " " << k << " " << radius;
        std::vector<unsigned char> visited(static_cast<std::size_t>(kq * k), 0);
        for (const auto& [j, r] : plan.pairs) visited[static_cast<std::size_t>((j - 1) * k + (r - 1))] = 1;
        EXPECT_EQ(rrf_matching_bound(kq, k, visited), plan.bound_units);
        for (std::size_t i = 0; i < visited.size(); ++i) {
          if (!visited[i]) continue;
          visited[i] = 0;
          EXPECT_LE(mq + mk - 2 * rrf_matching_bound(kq, k, visited), units) << "pair " << i << " is not needed";
          visited[i] = 1;
        }
      }
    }
  }
  // The case the issue names: top-10 against top-10 within L1 2 reads 9 or fewer of
  // the 100 (query rank, item rank) lists, against 40 for four whole classes.
  const RrfVisitPlan p = plan_rrf_visits(10, 10, 2 * kRrfUnit);
  std::printf("top-10, rho 2: %zu pairs:", p.pairs.size());
  for (const auto& [j, r] : p.pairs) std::printf(" (%d,%d)", j, r);
  std::printf("\n");
  EXPECT_LE(p.pairs.size(), 9u);
}

namespace {

// Adversarial data: few classes (every item shares most classes with every query), many
// sizes (top 0..n), states that are not ranks 1..k, and radii at the exact distances
// that occur (and one unit either side). `ids` are the class ids in play: the engine's
// signature has one bit per class id mod 64, exact below 64 and shared above.
void check_adversarial(const std::vector<std::int32_t>& ids, std::uint64_t seed) {
  Rng rng(seed);
  const int n = static_cast<int>(ids.size());
  BruteForceRrfIndex brute;
  InvertedRrfIndex inv;
  std::vector<Rrf> pool;
  auto random_ranked = [&](int top) {
    std::vector<std::int32_t> r = ids;
    for (int i = n - 1; i > 0; --i)
      std::swap(r[static_cast<std::size_t>(i)], r[rng.below(static_cast<std::uint64_t>(i) + 1)]);
    r.resize(static_cast<std::size_t>(std::min({top, n, kMaxRrfRank})));
    return by_rank(r);
  };
  for (int i = 0; i < 1500; ++i) {
    Rrf r;
    const int kind = static_cast<int>(rng.below(10));
    if (kind < 6) {
      r = random_ranked(10);
    } else if (kind < 8) {
      r = random_ranked(static_cast<int>(rng.below(15)));  // 0..14 entries
    } else {
      // Not ranks 1..k: arbitrary distinct classes with arbitrary ranks (repeats allowed).
      const int m = static_cast<int>(rng.below(6));
      std::vector<std::int32_t> cls;
      while (static_cast<int>(cls.size()) < std::min(m, n)) {
        const std::int32_t c = ids[rng.below(ids.size())];
        if (std::find(cls.begin(), cls.end(), c) == cls.end()) cls.push_back(c);
      }
      std::sort(cls.begin(), cls.end());
      for (const std::int32_t c : cls) r.entries.push_back({c, 1 + static_cast<std::int32_t>(rng.below(kMaxRrfRank))});
    }
    pool.push_back(r);
    const std::int32_t id = brute.add(r);
    ASSERT_EQ(id, inv.add(r));
  }
  std::vector<std::int32_t> a, b;
  long total = 0;
  for (int q = 0; q < 120; ++q) {
    const Rrf query =
        q % 7 == 6 ? pool[rng.below(pool.size())] : random_ranked(q % 5 == 0 ? static_cast<int>(rng.below(15)) : 10);
    std::vector<std::int64_t> radii{0, kRrfUnit, 2 * kRrfUnit, 3 * kRrfUnit};
    for (int t = 0; t < 3; ++t) {
      const std::int64_t d = l1_units(query, pool[rng.below(pool.size())]);
      for (std::int64_t e : {-1, 0, 1}) radii.push_back(d + e);
    }
    for (const std::int64_t units : radii) {
      brute.query(query, units, a);
      inv.query(query, units, b);
      ASSERT_EQ(a, b) << "query " << q << " radius units " << units;
      total += static_cast<long>(a.size());
      // The ids from `first` on, appended after what `out` holds.
      const auto first = static_cast<std::int32_t>(rng.below(pool.size() + 2));
      a.assign(1, -7);
      b.assign(1, -7);
      brute.query_from(query, units, first, a);
      inv.query_from(query, units, first, b);
      ASSERT_EQ(a, b) << "query_from " << first << ", query " << q << " radius units " << units;
    }
  }
  EXPECT_GT(total, 4000 * 14 / std::max(n, 14));
}

std::vector<std::int32_t> id_range(std::int32_t from, std::int32_t to) {  // [from, to)
  std::vector<std::int32_t> v;
  for (std::int32_t c = from; c < to; ++c) v.push_back(c);
  return v;
}

}  // namespace

TEST(RrfIndex, InvertedEqualsBruteForceAdversarial) { check_adversarial(id_range(0, 14), 31); }

// The training regime: 50 place classes, each its own signature bit (an exact class set).
TEST(RrfIndex, InvertedEqualsBruteForceAdversarialFiftyClasses) { check_adversarial(id_range(0, 50), 32); }

// Class ids that share signature bits (c and c + 64, c + 128), and ids far above 64.
TEST(RrfIndex, InvertedEqualsBruteForceAdversarialSharedBits) {
  std::vector<std::int32_t> ids = id_range(60, 68);
  for (const std::int32_t c : id_range(124, 132)) ids.push_back(c);
  for (const std::int32_t c : id_range(188, 190)) ids.push_back(c);
  check_adversarial(ids, 33);
  check_adversarial(id_range(100000, 100012), 34);
}

// Many distinct classes (the benchmark's regime: most lists are short): ranking swaps
// across the visited/unvisited boundary, e.g. the query's rank-1 class at item rank 4.
TEST(RrfIndex, InvertedEqualsBruteForceManyClasses) {
  Rng rng(37);
  BruteForceRrfIndex brute;
  InvertedRrfIndex inv;
  std::vector<std::vector<std::int32_t>> bases;
  for (int b = 0; b < 30; ++b) {
    std::vector<std::int32_t> r;
    while (r.size() < 14) {
      const auto c = static_cast<std::int32_t>(rng.below(500));
      if (std::find(r.begin(), r.end(), c) == r.end()) r.push_back(c);
    }
    bases.push_back(r);
  }
  auto perturbed = [&] {
    std::vector<std::int32_t> r = bases[rng.below(bases.size())];
    const int moves = static_cast<int>(rng.below(5));
    for (int m = 0; m < moves; ++m) {
      // Move one class to another rank (a rotation), or swap two.
      const std::size_t from = rng.below(r.size()), to = rng.below(r.size());
      if (rng.bernoulli(0.5)) {
        std::swap(r[from], r[to]);
      } else {
        const std::int32_t c = r[from];
        r.erase(r.begin() + static_cast<std::ptrdiff_t>(from));
        r.insert(r.begin() + static_cast<std::ptrdiff_t>(to), c);
      }
    }
    r.resize(10);
    return by_rank(r);
  };
  for (int i = 0; i < 4000; ++i) {
    const Rrf r = perturbed();
    ASSERT_EQ(brute.add(r), inv.add(r));
  }
  std::vector<std::int32_t> a, b;
  long total = 0;
  for (int q = 0; q < 500; ++q) {
    const Rrf query = perturbed();
    for (const double radius : {0.5, 1.0, 1.5, 2.0, 2.5}) {
      const auto units = static_cast<std::int64_t>(radius * kRrfUnit);
      brute.query(query, units, a);
      inv.query(query, units, b);
      ASSERT_EQ(a, b) << "query " << q << " radius " << radius;
      total += static_cast<long>(a.size());
    }
  }
  EXPECT_GT(total, 20000);
}
