#include "learning/state_index.h"

#include <algorithm>
#include <bit>
#include <limits>
#include <map>
#include <tuple>

namespace amm {

namespace {
// Per-thread "seen in this query" marks for deduplicating candidates from several lists.
struct Stamps {
  std::vector<std::uint32_t> mark;
  std::uint32_t now = 0;
  void begin(std::size_t n) {
    if (mark.size() < n) mark.resize(n, 0);
    if (++now == 0) {  // wrapped: old marks could collide
      std::fill(mark.begin(), mark.end(), 0);
      now = 1;
    }
  }
  bool first_visit(std::int32_t id) {
    auto& m = mark[static_cast<std::size_t>(id)];
    if (m == now) return false;
    m = now;
    return true;
  }
};
thread_local Stamps t_stamps;
}  // namespace

// ---- stored states ----

std::int32_t StoredCodes::store(std::uint64_t code) {
  codes_.push_back(code);
  return static_cast<std::int32_t>(codes_.size() - 1);
}

void StoredCodes::scan(std::uint64_t code, int radius, std::vector<std::int32_t>& out) const {
  out.clear();
  for (std::size_t i = 0; i < codes_.size(); ++i) {
    if (std::popcount(codes_[i] ^ code) <= radius) out.push_back(static_cast<std::int32_t>(i));
  }
}

std::int32_t StoredRrfs::store(const Rrf& rrf) {
  states_.push_back(rrf);
  return static_cast<std::int32_t>(states_.size() - 1);
}

void StoredRrfs::scan(const Rrf& rrf, std::int64_t radius_units, std::vector<std::int32_t>& out) const {
  out.clear();
  for (std::size_t i = 0; i < states_.size(); ++i) {
    if (l1_units(states_[i], rrf) <= radius_units) out.push_back(static_cast<std::int32_t>(i));
  }
}

void StoredRrfs::query_from(const Rrf& rrf, std::int64_t radius_units, std::int32_t first,
                            std::vector<std::int32_t>& out) const {
  for (auto i = static_cast<std::size_t>(std::max(first, 0)); i < states_.size(); ++i) {
    if (l1_units(states_[i], rrf) <= radius_units) out.push_back(static_cast<std::int32_t>(i));
  }
}

std::size_t StoredRrfs::stored_bytes() const {
  std::size_t b = states_.capacity() * sizeof(Rrf);
  for (const Rrf& r : states_) b += r.entries.capacity() * sizeof(RrfEntry);
  return b;
}

// ---- codes ----

std::uint32_t MultiIndexCodeIndex::part(std::uint64_t code, int k) {
  // Substrings of 22, 21 and 21 bits.
  switch (k) {
    case 0: return static_cast<std::uint32_t>(code & 0x3fffffULL);
    case 1: return static_cast<std::uint32_t>((code >> 22) & 0x1fffffULL);
    default: return static_cast<std::uint32_t>(code >> 43);
  }
}

std::int32_t MultiIndexCodeIndex::add(std::uint64_t code) {
  const std::int32_t id = store(code);
  for (int k = 0; k < 3; ++k) tables_[k][part(code, k)].push_back(id);
  return id;
}

void MultiIndexCodeIndex::query(std::uint64_t code, int radius, std::vector<std::int32_t>& out) const {
  out.clear();
  if (radius < 0) return;
  if (radius > 2) {  // pigeonhole needs radius < 3 substrings: scan
    scan(code, radius, out);
    return;
  }
  t_stamps.begin(codes_.size());
  for (int k = 0; k < 3; ++k) {
    const auto it = tables_[k].find(part(code, k));
    if (it == tables_[k].end()) continue;
    for (const std::int32_t id : it->second) {
      if (!t_stamps.first_visit(id)) continue;
      if (std::popcount(codes_[static_cast<std::size_t>(id)] ^ code) <= radius) out.push_back(id);
    }
  }
  std::sort(out.begin(), out.end());
}

std::size_t MultiIndexCodeIndex::bytes() const {
  std::size_t b = stored_bytes();
  for (const auto& t : tables_) {
    b += t.bucket_count() * sizeof(void*);
    for (const auto& [k, v] : t) b += sizeof(k) + sizeof(v) + 2 * sizeof(void*) + v.capacity() * sizeof(std::int32_t);
  }
  return b;
}

// ---- RRFs ----

std::int64_t rrf_mass_units(const Rrf& rrf) {
  std::int64_t m = 0;
  for (const RrfEntry& e : rrf.entries) m += e.units();
  return m;
}

std::int32_t ClassListRrfIndex::add(const Rrf& rrf) {
  const std::int32_t id = store(rrf);
  for (const RrfEntry& e : rrf.entries) postings_[e.cls].push_back(id);
  return id;
}

void ClassListRrfIndex::query(const Rrf& rrf, std::int64_t radius_units, std::vector<std::int32_t>& out) const {
  out.clear();
  if (radius_units < 0) return;
  // A state sharing none of the query's classes of ranks 1..m is at least their mass
  // away; m is the shortest prefix (by rank) whose mass exceeds the radius.
  thread_local std::vector<RrfEntry> by_rank;
  by_rank.assign(rrf.entries.begin(), rrf.entries.end());
  std::sort(by_rank.begin(), by_rank.end(), [](const RrfEntry& a, const RrfEntry& b) { return a.rank < b.rank; });
  std::size_t m = 0;
  std::int64_t mass = 0;
  while (m < by_rank.size() && mass <= radius_units) mass += by_rank[m++].units();
  if (mass <= radius_units) {  // too light to need sharing: scan
    scan(rrf, radius_units, out);
    return;
  }
  t_stamps.begin(states_.size());
  for (std::size_t j = 0; j < m; ++j) {
    const auto it = postings_.find(by_rank[j].cls);
    if (it == postings_.end()) continue;
    for (const std::int32_t id : it->second) {
      if (!t_stamps.first_visit(id)) continue;
      if (l1_units(states_[static_cast<std::size_t>(id)], rrf) <= radius_units) out.push_back(id);
    }
  }
  std::sort(out.begin(), out.end());
}

std::size_t ClassListRrfIndex::bytes() const {
  std::size_t b = stored_bytes();
  b += postings_.bucket_count() * sizeof(void*);
  for (const auto& [k, v] : postings_)
    b += sizeof(k) + sizeof(v) + 2 * sizeof(void*) + v.capacity() * sizeof(std::int32_t);
  return b;
}

// ---- RRFs by (class, rank) ----
//
// L1 in units between a query of ranks 1..kq and an item of ranks 1..k is
// Mq + Mk - 2 S, Mq and Mk their masses and S the sum over shared classes of
// min(U/j, U/r) = U / max(j, r) (j the class's rank in the query, r in the item): for a
// shared class |U/j - U/r| = U/j + U/r - 2 min(U/j, U/r), every term a whole number of
// units. The shared classes pair query ranks with item ranks one to one (a matching).
// An item found in none of the posting lists (c_j, r) of a set V of pairs has all its
// pairs outside V, so S is at most the best matching that avoids V; when twice that is
// below Mq + Mk - radius, no such item is within the radius.

std::int64_t rrf_matching_bound(int query_size, int item_size, const std::vector<unsigned char>& visited) {
  // Maximum-weight assignment on the square matrix of side max(kq, k), a visited or
  // padding pair weighing 0 (leaving both unmatched), by the Hungarian method on
  // cost = -weight (exact in int64: at most 40 terms of at most kRrfUnit).
  const int n = std::max(query_size, item_size);
  if (n == 0) return 0;
  auto weight = [&](int j, int r) -> std::int64_t {  // 1-based
    if (j > query_size || r > item_size) return 0;
    if (visited[static_cast<std::size_t>((j - 1) * item_size + (r - 1))]) return 0;
    return kRrfUnit / std::max(j, r);
  };
  constexpr std::int64_t kInf = std::numeric_limits<std::int64_t>::max() / 4;
  std::vector<std::int64_t> u(static_cast<std::size_t>(n) + 1, 0), v(static_cast<std::size_t>(n) + 1, 0);
  std::vector<int> match(static_cast<std::size_t>(n) + 1, 0), way(static_cast<std::size_t>(n) + 1, 0);
  for (int i = 1; i <= n; ++i) {
    match[0] = i;
    int j0 = 0;
    std::vector<std::int64_t> minv(static_cast<std::size_t>(n) + 1, kInf);
    std::vector<char> used(static_cast<std::size_t>(n) + 1, 0);
    do {
      used[static_cast<std::size_t>(j0)] = 1;
      const int i0 = match[static_cast<std::size_t>(j0)];
      std::int64_t delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[static_cast<std::size_t>(j)]) continue;
        const std::int64_t cur = -weight(i0, j) - u[static_cast<std::size_t>(i0)] - v[static_cast<std::size_t>(j)];
        if (cur < minv[static_cast<std::size_t>(j)]) {
          minv[static_cast<std::size_t>(j)] = cur;
          way[static_cast<std::size_t>(j)] = j0;
        }
        if (minv[static_cast<std::size_t>(j)] < delta) {
          delta = minv[static_cast<std::size_t>(j)];
          j1 = j;
        }
      }
      for (int j = 0; j <= n; ++j) {
        if (used[static_cast<std::size_t>(j)]) {
          u[static_cast<std::size_t>(match[static_cast<std::size_t>(j)])] += delta;
          v[static_cast<std::size_t>(j)] -= delta;
        } else {
          minv[static_cast<std::size_t>(j)] -= delta;
        }
      }
      j0 = j1;
    } while (match[static_cast<std::size_t>(j0)] != 0);
    do {
      const int j1 = way[static_cast<std::size_t>(j0)];
      match[static_cast<std::size_t>(j0)] = match[static_cast<std::size_t>(j1)];
      j0 = j1;
    } while (j0);
  }
  std::int64_t total = 0;
  for (int j = 1; j <= n; ++j) total += weight(match[static_cast<std::size_t>(j)], j);
  return total;
}

RrfVisitPlan plan_rrf_visits(int query_size, int item_size, std::int64_t radius_units) {
  RrfVisitPlan plan;
  std::int64_t mq = 0, mk = 0;
  for (int j = 1; j <= query_size; ++j) mq += kRrfUnit / j;
  for (int r = 1; r <= item_size; ++r) mk += kRrfUnit / r;
  const std::int64_t need = mq + mk - radius_units;  // inside iff 2 S >= need
  if (need <= 0) {                                   // S = 0 is inside: sharing nothing does not rule an item out
    plan.scan_all = true;
    return plan;
  }
  const auto cells = static_cast<std::size_t>(query_size) * static_cast<std::size_t>(item_size);
  std::vector<unsigned char> visited(cells, 0);
  auto safe = [&](std::int64_t* bound) {
    const std::int64_t b = rrf_matching_bound(query_size, item_size, visited);
    if (bound) *bound = b;
    return 2 * b < need;
  };
  // Greedy: the heaviest pairs first (a pair (j, r) is worth 1/max(j, r)), near the
  // diagonal first among equals; then drop every pair the proof does not need.
  std::vector<std::pair<std::int32_t, std::int32_t>> order;
  for (int j = 1; j <= query_size; ++j) {
    for (int r = 1; r <= item_size; ++r) order.emplace_back(j, r);
  }
  std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
    const int ma = std::max(a.first, a.second), mb = std::max(b.first, b.second);
    if (ma != mb) return ma < mb;
    const int da = std::abs(a.first - a.second), db = std::abs(b.first - b.second);
    if (da != db) return da < db;
    return a < b;
  });
  // Whole shells (pairs of equal worth) at a time: at most 40 assignment problems.
  std::size_t taken = 0, shell_start = 0;
  while (!safe(nullptr)) {  // all pairs visited is safe (need > 0), so this ends
    shell_start = taken;
    const int m = std::max(order[taken].first, order[taken].second);
    while (taken < order.size() && std::max(order[taken].first, order[taken].second) == m) {
      const auto [j, r] = order[taken++];
      visited[static_cast<std::size_t>((j - 1) * item_size + (r - 1))] = 1;
    }
  }
  // Pruning tries every taken pair when there are few, else the last shell's.
  const std::size_t prune_from = taken <= 100 ? 0 : shell_start;
  for (std::size_t t = taken; t-- > prune_from;) {
    const auto [j, r] = order[t];
    unsigned char& cell = visited[static_cast<std::size_t>((j - 1) * item_size + (r - 1))];
    cell = 0;
    if (!safe(nullptr)) cell = 1;
  }
  for (int j = 1; j <= query_size; ++j) {
    for (int r = 1; r <= item_size; ++r) {
      if (visited[static_cast<std::size_t>((j - 1) * item_size + (r - 1))]) plan.pairs.emplace_back(j, r);
    }
  }
  safe(&plan.bound_units);
  return plan;
}

namespace {

// The size k when the entries' ranks are exactly 1..k, else -1.
int ranks_one_to_k(const Rrf& rrf) {
  const auto k = static_cast<int>(rrf.entries.size());
  std::uint64_t seen = 0;
  for (const RrfEntry& e : rrf.entries) {
    if (e.rank < 1 || e.rank > k || e.rank > kMaxRrfRank) return -1;
    const std::uint64_t bit = 1ULL << (e.rank - 1);
    if (seen & bit) return -1;
    seen |= bit;
  }
  return k;
}

// One of 64 bits for a class: its id mod 64, so distinct classes below 64 (a scenario's
// 50 place classes) never share a bit and the signature is the exact class set.
int class_bit_index(std::int32_t cls) { return static_cast<int>(static_cast<std::uint32_t>(cls) & 63u); }
std::uint64_t class_bit(std::int32_t cls) { return 1ULL << class_bit_index(cls); }

std::uint64_t posting_key(std::int32_t cls, std::int32_t rank) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(cls)) << 8) | static_cast<std::uint64_t>(rank);
}

// The query's classes by rank, its classes below 64 by direct lookup and the others in
// a small open-addressing table class -> rank.
struct QueryTable {
  static constexpr int kSlots = 128;  // > 2 x kMaxRrfRank: short probes
  std::int32_t cls[kSlots];
  std::int32_t rank[kSlots];  // 0: an empty slot
  std::int8_t small[64];      // rank of class c < 64, or 0
  bool any_large = false;     // a class >= 64 (or negative) is in the table
  std::int32_t by_rank[kMaxRrfRank + 1];
  std::uint64_t mask = 0;   // the bits of the query's classes
  std::int64_t weight[64];  // per bit: the sum of 1/j (units) of the query ranks j on it
  // The sum of weight[] over the set bits of byte b of a signature, by that byte's value,
  // for the bytes with a query bit (`active`): a bound in a fixed number of loads.
  std::int64_t byte_weight[8][256];
  int active[8];
  int n_active = 0;
  std::vector<RrfEntry> built;  // the query of the tables (the 24 actions ask with one state)
  void build(const Rrf& q) {
    if (n_active > 0 && q.entries == built) return;
    built = q.entries;
    std::fill(rank, rank + kSlots, 0);
    std::fill(weight, weight + 64, 0);
    std::fill(small, small + 64, 0);
    mask = 0;
    any_large = false;
    for (const RrfEntry& e : q.entries) {
      by_rank[e.rank] = e.cls;
      mask |= class_bit(e.cls);
      weight[class_bit_index(e.cls)] += kRrfUnit / e.rank;
      if (static_cast<std::uint32_t>(e.cls) < 64) {
        small[e.cls] = static_cast<std::int8_t>(e.rank);
        continue;
      }
      any_large = true;
      std::uint32_t h = slot(e.cls);
      while (rank[h] != 0) h = (h + 1) & (kSlots - 1);
      cls[h] = e.cls;
      rank[h] = e.rank;
    }
    n_active = 0;
    for (int b = 0; b < 8; ++b) {
      if (((mask >> (8 * b)) & 255u) == 0) continue;
      active[n_active++] = b;
      std::int64_t* t = byte_weight[b];
      t[0] = 0;
      for (unsigned x = 1; x < 256; ++x) t[x] = t[x & (x - 1)] + weight[8 * b + std::countr_zero(x)];
    }
    if (n_active == 0) built.clear();  // an empty query: nothing cached (n_active marks a build)
  }
  std::int64_t signature_weight(std::uint64_t signature) const {
    std::int64_t w = 0;
    for (int i = 0; i < n_active; ++i) w += byte_weight[active[i]][(signature >> (8 * active[i])) & 255u];
    return w;
  }
  static std::uint32_t slot(std::int32_t c) {
    return (static_cast<std::uint32_t>(c) * 2654435761u) >> 25;  // top 7 bits
  }
  std::int32_t find(std::int32_t c) const {  // rank, or 0
    if (static_cast<std::uint32_t>(c) < 64) return small[c];
    if (!any_large) return 0;
    for (std::uint32_t h = slot(c);; h = (h + 1) & (kSlots - 1)) {
      if (rank[h] == 0) return 0;  // an empty slot: any class value can be stored
      if (cls[h] == c) return rank[h];
    }
  }
};

thread_local QueryTable t_query;  // the last query's tables (kept while it repeats)

// Per-thread marks of the rows that passed the bound, one bit per row: read back in
// row order they come out deduplicated and ascending without a sort. Every word is
// zero between queries (the reader clears what it reads).
struct RowMarks {
  std::vector<std::uint64_t> words;
  std::size_t lo = 0, hi = 0;  // the words [lo, hi) may be non-zero
  std::size_t marked = 0;      // mark() calls since begin(): at least the rows marked
  void begin(std::size_t rows) {
    if (words.size() < rows / 64 + 1) words.resize(rows / 64 + 1, 0);
    lo = words.size();
    hi = 0;
    marked = 0;
  }
  void mark(std::int32_t row) {
    ++marked;
    const auto w = static_cast<std::size_t>(row) >> 6;
    words[w] |= 1ULL << (static_cast<unsigned>(row) & 63u);
    lo = std::min(lo, w);
    hi = std::max(hi, w + 1);
  }
  template <class F>
  void drain(F&& f) {  // f(row) for each marked row, ascending; clears the marks
    for (std::size_t w = lo; w < hi; ++w) {
      for (std::uint64_t bits = words[w]; bits; bits &= bits - 1) {
        f(static_cast<std::int32_t>(w * 64 + static_cast<std::size_t>(std::countr_zero(bits))));
      }
      words[w] = 0;
    }
  }
};

using PlanKey = std::tuple<int, int, std::int64_t>;

// kRrfUnit / m without a 64-bit division per shared class (vpr/rrf.h).
constexpr const auto& kUnits = detail::kRrfUnits;

// min(1/j, 1/r) in units for query rank j and item rank r, 0 when j = 0 (the class is
// not the query's): a shared class's part of S by one load, without a branch.
struct SharedUnitTable {
  std::int64_t v[kMaxRrfRank + 1][kMaxRrfRank + 1] = {};
  constexpr SharedUnitTable() {
    for (int j = 1; j <= kMaxRrfRank; ++j) {
      for (int r = 1; r <= kMaxRrfRank; ++r) v[j][r] = kRrfUnit / std::max(j, r);
    }
  }
};
constexpr SharedUnitTable kShared{};

// The mass of an item with ranks 1..k in units (the sum of 1/r), for k up to kMaxRrfRank:
// the M_k of a group's inside test.
struct RankMassTable {
  std::int64_t v[kMaxRrfRank + 1] = {};
  constexpr RankMassTable() {
    for (int k = 1; k <= kMaxRrfRank; ++k) v[k] = v[k - 1] + kRrfUnit / k;
  }
};
constexpr RankMassTable kRankMass{};

// S of row `row` of a group of size k against the query of `table`: one table load per
// class (a group whose classes are all below 64 looks each one up directly).
template <class Group>
std::int64_t row_shared(const Group& g, std::size_t k, std::int32_t row, const QueryTable& table) {
  const std::int32_t* cls = g.classes.data() + static_cast<std::size_t>(row) * k;
  std::int64_t shared = 0;
  if (g.small_classes) {
    for (std::size_t r = 0; r < k; ++r) shared += kShared.v[table.small[cls[r]]][r + 1];
  } else {
    for (std::size_t r = 0; r < k; ++r) shared += kShared.v[table.find(cls[r])][r + 1];
  }
  return shared;
}
}  // namespace

std::int32_t InvertedRrfIndex::add(const Rrf& rrf) {
  const std::int32_t id = store(rrf);
  const int k = ranks_one_to_k(rrf);
  if (k < 0) {
    irregular_.push_back(id);
    where_.emplace_back(-1, 0);
    return id;
  }
  if (groups_.size() <= static_cast<std::size_t>(k)) groups_.resize(static_cast<std::size_t>(k) + 1);
  Group& g = groups_[static_cast<std::size_t>(k)];
  const auto row = static_cast<std::int32_t>(g.ids.size());
  g.ids.push_back(id);
  where_.emplace_back(k, row);
  const std::size_t base = g.classes.size();
  g.classes.resize(base + static_cast<std::size_t>(k));
  std::uint64_t signature = 0;
  for (const RrfEntry& e : rrf.entries) signature |= class_bit(e.cls);
  for (const RrfEntry& e : rrf.entries) {
    if (static_cast<std::uint32_t>(e.cls) >= 64) g.small_classes = false;
    g.classes[base + static_cast<std::size_t>(e.rank - 1)] = e.cls;
    g.postings[posting_key(e.cls, e.rank)].push_back({signature, row});
  }
  return id;
}

void InvertedRrfIndex::query(const Rrf& rrf, std::int64_t radius_units, std::vector<std::int32_t>& out) const {
  out.clear();
  if (radius_units < 0) return;
  const int kq = ranks_one_to_k(rrf);
  if (kq < 0) {  // not ranks 1..k (make_rrf never gives one): no plan applies
    scan(rrf, radius_units, out);
    return;
  }
  QueryTable& table = t_query;
  table.build(rrf);
  const std::int64_t mq = rrf_mass_units(rrf);
  thread_local std::map<PlanKey, RrfVisitPlan> plans;
  int sources = irregular_.empty() ? 0 : 1;  // groups and irregular states that can add ids
  for (std::size_t k = 0; k < groups_.size(); ++k) {
    const Group& g = groups_[k];
    if (g.ids.empty()) continue;
    const PlanKey key{kq, static_cast<int>(k), radius_units};
    auto it = plans.find(key);
    if (it == plans.end()) {
      if (plans.size() >= 4096) plans.clear();  // many different radii: keep the cache bounded
      it = plans.emplace(key, plan_rrf_visits(kq, static_cast<int>(k), radius_units)).first;
    }
    const RrfVisitPlan& plan = it->second;
    const std::int64_t need = mq + kRankMass.v[k] - radius_units;  // inside iff 2 S >= need
    // Exact S of a row; its id is written to a scratch buffer unconditionally and kept
    // when inside (no branch on the outcome), then the kept ones are appended to `out`
    // (whose capacity thus follows its size: the neighbour cache keeps these lists).
    thread_local std::vector<std::int32_t> found;
    std::size_t n = 0;
    auto verify = [&](std::int32_t row) {
      found[n] = g.ids[static_cast<std::size_t>(row)];
      n += 2 * row_shared(g, k, row, table) >= need ? 1 : 0;
    };
    auto keep = [&] { out.insert(out.end(), found.begin(), found.begin() + static_cast<std::ptrdiff_t>(n)); };
    ++sources;
    if (plan.scan_all) {
      if (found.size() < g.ids.size()) found.resize(g.ids.size());
      for (std::size_t row = 0; row < g.ids.size(); ++row) verify(static_cast<std::int32_t>(row));
      keep();
      continue;
    }
    // Before reading a row, its signature bounds S: the pair of the list itself, plus
    // 1/j for every other query rank j whose class's bit the row has (a shared class
    // always has its bit; min(1/j, 1/r) <= 1/j). With classes below 64 the signature is
    // the row's class set, so only rows sharing enough of the query's best classes
    // pass. The rows that pass are prefetched and marked (a row in several lists once),
    // then verified in row order, so their cache misses overlap and the ids come out
    // ascending.
    thread_local RowMarks marks;
    marks.begin(g.ids.size());
    for (const auto& [j, r] : plan.pairs) {
      const auto p = g.postings.find(posting_key(table.by_rank[j], r));
      if (p == g.postings.end()) continue;
      // The list's own class has its bit in every row here: its 1/j is taken out once.
      const std::int64_t own = kUnits.by_rank[std::max(j, r)] - kUnits.by_rank[j];
      for (const Posting& e : p->second) {
        if (2 * (own + table.signature_weight(e.signature)) >= need) {
          const std::int32_t* cls = g.classes.data() + static_cast<std::size_t>(e.row) * k;
          __builtin_prefetch(cls);
          __builtin_prefetch(cls + k - 1);
          marks.mark(e.row);
        }
      }
    }
    if (found.size() < marks.marked) found.resize(marks.marked);  // room for every marked row
    marks.drain(verify);
    keep();
  }
  for (const std::int32_t id : irregular_) {
    if (l1_units(states_[static_cast<std::size_t>(id)], rrf) <= radius_units) out.push_back(id);
  }
  // Each group's ids come out ascending; several groups or irregular states interleave.
  if (sources > 1) std::sort(out.begin(), out.end());
}

void InvertedRrfIndex::query_from(const Rrf& rrf, std::int64_t radius_units, std::int32_t first,
                                  std::vector<std::int32_t>& out) const {
  const int kq = ranks_one_to_k(rrf);
  if (kq < 0 || radius_units < 0) {
    if (radius_units >= 0) StoredRrfs::query_from(rrf, radius_units, first, out);
    return;
  }
  QueryTable& table = t_query;
  table.build(rrf);
  const std::int64_t mq = rrf_mass_units(rrf);
  for (auto id = static_cast<std::size_t>(std::max(first, 0)); id < states_.size(); ++id) {
    const auto [k, row] = where_[id];
    bool inside;
    if (k < 0) {
      inside = l1_units(states_[id], rrf) <= radius_units;
    } else {
      inside = 2 * row_shared(groups_[static_cast<std::size_t>(k)], static_cast<std::size_t>(k), row, table) >=
               mq + kRankMass.v[k] - radius_units;
    }
    if (inside) out.push_back(static_cast<std::int32_t>(id));
  }
}

std::size_t InvertedRrfIndex::bytes() const {
  std::size_t b = stored_bytes() + irregular_.capacity() * sizeof(std::int32_t) + groups_.capacity() * sizeof(Group) +
                  where_.capacity() * sizeof(where_[0]);
  for (const Group& g : groups_) {
    b += (g.ids.capacity() + g.classes.capacity()) * sizeof(std::int32_t);
    b += g.postings.bucket_count() * sizeof(void*);
    for (const auto& [k, v] : g.postings) b += sizeof(k) + sizeof(v) + 2 * sizeof(void*) + v.capacity() * sizeof(v[0]);
  }
  return b;
}

}  // namespace amm
