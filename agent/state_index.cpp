#include "agent/state_index.h"

#include <algorithm>
#include <bit>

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

std::int32_t InvertedRrfIndex::add(const Rrf& rrf) {
  const std::int32_t id = store(rrf);
  for (const RrfEntry& e : rrf.entries) postings_[e.cls].push_back(id);
  return id;
}

void InvertedRrfIndex::query(const Rrf& rrf, std::int64_t radius_units, std::vector<std::int32_t>& out) const {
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

std::size_t InvertedRrfIndex::bytes() const {
  std::size_t b = stored_bytes();
  b += postings_.bucket_count() * sizeof(void*);
  for (const auto& [k, v] : postings_) b += sizeof(k) + sizeof(v) + 2 * sizeof(void*) + v.capacity() * sizeof(std::int32_t);
  return b;
}

}  // namespace amm
