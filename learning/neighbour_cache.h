// Remembered neighbour lists of the NNQL states a planner meets again and again.
//
// Promise: neighbours(m, action, s) returns exactly what m.neighbours(s, radius) would
// return now (the ids of the items within the radius, ascending), as long as the memory
// only ever grows by appending items (NNQL never removes one; q values may change, ids do
// not). A list is kept per (state, action) with how many items it has seen; on a repeat
// only the items appended since are tested one by one, or the index is asked afresh when
// many were appended. prepare(memory, s, actions) readies the lists of s before a step
// asks about the actions it marks: on RRF states of fast memories (and `shared_index`),
// when one of those lists is missing (s met for the first time, or since the lists were
// dropped), one query of a distinct-state index over all the memories
// (learning/distinct_state_index.h) gives the lists of every action, and replaces those
// of s that are missing or stale; they are then kept up to date like the others, and
// neighbours() returns the same ids as without prepare(). The cache is one planner's (not shared
// across threads) and its lists stay under a byte budget: past it, they are emptied and
// start again (the distinct-state index, about the memories' own size, is kept: it is
// exact whatever the lists). Results never depend on it. Why it pays: with coarse place
// classes most training states recur, and a radius query then reads most of the memory
// (docs/PERFORMANCE.md, "Training").
#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "learning/action_memory.h"
#include "learning/distinct_state_index.h"

namespace amm {

struct NeighbourCacheDef {
  bool enabled = true;  // false: every call asks the index (the baseline of benchmarks and tests)
  // prepare() on RRF states of fast memories: a new state's lists for every action from
  // one distinct-state query (false: prepare() does nothing, and neighbours() asks each
  // action's own index: the reference of tests and benchmarks).
  bool shared_index = true;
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
  // Readies the lists of s for the actions a with actions[a] (at least memory.actions()
  // flags; `memory` holds the memories neighbours() is asked with, memory.action(a) for a).
  void prepare(const QMemory& memory, const NnqlState& s, const std::vector<std::uint8_t>& actions);
  double radius() const { return radius_; }
  void clear();  // the lists and the distinct-state index
  std::size_t bytes() const { return bytes_ + distinct_.bytes(); }
  std::size_t list_bytes() const { return bytes_; }  // what the budget bounds
  long hits() const { return hits_; }                // lists brought up to date by the appended items
  long misses() const { return misses_; }            // lists from an action's own index
  long shared_queries() const { return shared_; }    // prepare()s that asked the distinct-state index
  const DistinctStateIndex& distinct_states() const { return distinct_; }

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
  void clear_lists();
  // The lists of s (at least `actions` of them), created empty when s is new; past the
  // budget every list is dropped first.
  std::vector<List>& lists_of(const NnqlState& s, std::size_t actions);
  // `list` made equal to m's neighbours of s, from what it has seen.
  const std::vector<std::int32_t>& bring_up_to_date(const ActionMemory& m, const NnqlState& s, List& list);

  StateKind kind_;
  double radius_;
  NeighbourCacheDef def_;
  std::unordered_map<Key, std::vector<List>, KeyHash> lists_;
  std::vector<List>* last_ = nullptr;  // the lists of the state asked last (in lists_)
  std::uint64_t last_code_ = 0;
  std::vector<RrfEntry> last_rrf_;
  std::size_t bytes_ = 0;
  long hits_ = 0, misses_ = 0, shared_ = 0;
  std::vector<std::int32_t> uncached_;
  DistinctStateIndex distinct_;                          // a copy starts empty
  std::vector<std::vector<std::int32_t>> shared_lists_;  // scratch: its answer
};

}  // namespace amm
