#include "learning/action_memory.h"

#include <algorithm>
#include <bit>
#include <cmath>

namespace amm {

namespace {
std::int64_t rrf_radius_units(double radius) {
  return static_cast<std::int64_t>(std::floor(radius * static_cast<double>(kRrfUnit) + 0.5));
}
}  // namespace

ActionMemory::ActionMemory(StateKind kind, bool fast) : kind_(kind) {
  if (kind == StateKind::Code) {
    codes_ = fast ? std::unique_ptr<CodeIndex>(new MultiIndexCodeIndex)
                  : std::unique_ptr<CodeIndex>(new BruteForceCodeIndex);
  } else {
    rrfs_ = fast ? std::unique_ptr<RrfIndex>(new InvertedRrfIndex) : std::unique_ptr<RrfIndex>(new BruteForceRrfIndex);
  }
}

void ActionMemory::neighbours(const NnqlState& s, double radius, std::vector<std::int32_t>& out) const {
  if (kind_ == StateKind::Code) {
    codes_->query(s.code, static_cast<int>(std::floor(radius + 1e-9)), out);
  } else {
    rrfs_->query(s.rrf, rrf_radius_units(radius), out);
  }
}

bool ActionMemory::within(const NnqlState& s, std::int32_t id, double radius) const {
  if (kind_ == StateKind::Code) {
    return std::popcount(codes_->state(id) ^ s.code) <= static_cast<int>(std::floor(radius + 1e-9));
  }
  return l1_units(rrfs_->state(id), s.rrf) <= rrf_radius_units(radius);
}

void ActionMemory::neighbours_from(const NnqlState& s, double radius, std::int32_t first,
                                   std::vector<std::int32_t>& out) const {
  if (kind_ == StateKind::Rrf) {
    rrfs_->query_from(s.rrf, rrf_radius_units(radius), first, out);
    return;
  }
  for (std::int32_t id = std::max(first, 0); id < static_cast<std::int32_t>(size()); ++id) {
    if (within(s, id, radius)) out.push_back(id);
  }
}

std::uint64_t state_hash(StateKind kind, const NnqlState& s) {
  if (kind == StateKind::Code) return s.code * 0x9e3779b97f4a7c15ULL;
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a over the entries
  for (const RrfEntry& e : s.rrf.entries) {
    h = (h ^ static_cast<std::uint32_t>(e.cls)) * 1099511628211ULL;
    h = (h ^ static_cast<std::uint32_t>(e.rank)) * 1099511628211ULL;
  }
  return h ^ (h >> 29);
}

std::int32_t ActionMemory::insert(const NnqlState& s, double value) {
  q.push_back(value);
  const std::int32_t id = kind_ == StateKind::Code ? codes_->add(s.code) : rrfs_->add(s.rrf);
  by_hash_[state_hash(kind_, s)].push_back(id);
  return id;
}

bool ActionMemory::contains(const NnqlState& s) const {
  const auto it = by_hash_.find(state_hash(kind_, s));
  if (it == by_hash_.end()) return false;
  for (const std::int32_t id : it->second) {
    if (kind_ == StateKind::Code ? codes_->state(id) == s.code : rrfs_->state(id) == s.rrf) return true;
  }
  return false;
}

std::size_t ActionMemory::bytes() const {
  return q.capacity() * sizeof(double) + (codes_ ? codes_->bytes() : rrfs_->bytes());
}

QMemory::QMemory(StateKind kind, int actions, bool fast) : kind_(kind) {
  memories_.reserve(static_cast<std::size_t>(actions));
  for (int a = 0; a < actions; ++a) memories_.emplace_back(kind, fast);
}

std::size_t QMemory::items() const {
  std::size_t n = 0;
  for (const auto& m : memories_) n += m.size();
  return n;
}

std::size_t QMemory::bytes() const {
  std::size_t n = 0;
  for (const auto& m : memories_) n += m.bytes();
  return n;
}

}  // namespace amm
