// The Q memory of NNQL: per action, the states met in training with their q values,
// behind an exact radius-search index (learning/state_index.h).
//
// Promise: items are only appended (ids 0, 1, 2, ... per action, never removed);
// neighbours(s, radius) gives the ids within the radius in ascending order, the same for
// the fast and the brute-force engine. States are the RRF of the LMD under a place
// recognizer (L1 radius, exact units, vpr/rrf.h), or the raw 64-bit code (Hamming radius:
// floor(radius) bits).
#pragma once

#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include "learning/state_index.h"
#include "vpr/rrf.h"

namespace amm {

enum class StateKind : std::uint32_t { Rrf = 0, Code = 1 };

// A state as NNQL sees it.
struct NnqlState {
  std::uint64_t code = 0;
  Rrf rrf;
  int ground = 0;  // the new-ground feature's value (learning/nnql.h, NnqlGround); 0 without one
};

// A hash of what identifies a state of this kind: the code, or the RRF's entries (codes
// with the same RRF are one RRF state).
std::uint64_t state_hash(StateKind kind, const NnqlState& s);

// The Q memory of one action.
class ActionMemory {
 public:
  ActionMemory(StateKind kind, bool fast);
  void neighbours(const NnqlState& s, double radius, std::vector<std::int32_t>& out) const;
  // Whether item `id` lies within `radius` of s, by the same rule as neighbours().
  bool within(const NnqlState& s, std::int32_t id, double radius) const;
  // Appends the ids from `first` on within `radius` of s, ascending (the items appended
  // since a neighbours() call; each tested in turn).
  void neighbours_from(const NnqlState& s, double radius, std::int32_t first, std::vector<std::int32_t>& out) const;
  std::int32_t insert(const NnqlState& s, double q);
  // Whether a state identical to s is stored (distance 0): a hash lookup.
  bool contains(const NnqlState& s) const;
  std::size_t size() const { return q.size(); }
  std::size_t bytes() const;
  const CodeIndex* codes() const { return codes_.get(); }
  const RrfIndex* rrfs() const { return rrfs_.get(); }

  std::vector<double> q;

 private:
  StateKind kind_;
  std::unique_ptr<CodeIndex> codes_;
  std::unique_ptr<RrfIndex> rrfs_;
  std::unordered_map<std::uint64_t, std::vector<std::int32_t>> by_hash_;  // state_hash -> ids
};

class QMemory {
 public:
  QMemory(StateKind kind, int actions, bool fast);
  StateKind kind() const { return kind_; }
  int actions() const { return static_cast<int>(memories_.size()); }
  ActionMemory& action(int a) { return memories_[static_cast<std::size_t>(a)]; }
  const ActionMemory& action(int a) const { return memories_[static_cast<std::size_t>(a)]; }
  std::size_t items() const;
  std::size_t bytes() const;

 private:
  StateKind kind_;
  std::vector<ActionMemory> memories_;
};

}  // namespace amm
