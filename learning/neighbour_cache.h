// Remembered neighbour lists of the NNQL states a planner meets again and again.
//
// Promise: neighbours(m, action, s) returns exactly what m.neighbours(s, radius) would
// return now (the ids of the items within the radius, ascending), as long as the memory
// only ever grows by appending items (NNQL never removes one; q values may change, ids do
// not). A list is kept per (state, action) with how many items it has seen; on a repeat
// only the items appended since are tested one by one, or the index is asked afresh when
// many were appended. The cache is one planner's (not shared across threads) and stays
// under a byte budget: past it, it is emptied and starts again (results never depend on
// it). Why it pays: with coarse place classes most training states recur, and a radius
// query then reads most of the memory (docs/PERFORMANCE.md, "Training").
#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "learning/action_memory.h"

namespace amm {

struct NeighbourCacheDef {
  bool enabled = true;  // false: every call asks the index (the baseline of benchmarks and tests)
  std::size_t budget_bytes = std::size_t{256} << 20;  // emptied past this
  std::size_t rescan_after = 256;                     // appended items past which the index is asked afresh
};

class NeighbourCache {
 public:
  NeighbourCache(StateKind kind, double radius, const NeighbourCacheDef& def = {});
  // A copy has the same settings and starts empty (a cache belongs to one planner).
  NeighbourCache(const NeighbourCache& other);
  NeighbourCache& operator=(const NeighbourCache&) = delete;
  NeighbourCache(NeighbourCache&&) = default;
  NeighbourCache& operator=(NeighbourCache&&) = default;
  // The ids of m's items within the radius of s; `action` names m (lists are per action).
  // The reference is valid until the next call.
  const std::vector<std::int32_t>& neighbours(const ActionMemory& m, int action, const NnqlState& s);
  double radius() const { return radius_; }
  void clear();
  std::size_t bytes() const { return bytes_; }
  long hits() const { return hits_; }
  long misses() const { return misses_; }

 private:
  struct List {
    std::vector<std::int32_t> ids;
    std::size_t seen = 0;  // items of the memory tested so far
    bool known = false;
  };
  struct Key {
    std::uint64_t code = 0;
    std::vector<RrfEntry> rrf;
    std::uint64_t hash = 0;  // state_hash (learning/action_memory.h)
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const { return static_cast<std::size_t>(k.hash); }
  };
  Key key_of(const NnqlState& s) const;

  StateKind kind_;
  double radius_;
  NeighbourCacheDef def_;
  std::unordered_map<Key, std::vector<List>, KeyHash> lists_;
  std::vector<List>* last_ = nullptr;  // the lists of the state asked last (in lists_)
  std::uint64_t last_code_ = 0;
  std::vector<RrfEntry> last_rrf_;
  std::size_t bytes_ = 0;
  long hits_ = 0, misses_ = 0;
  std::vector<std::int32_t> uncached_;
};

}  // namespace amm
