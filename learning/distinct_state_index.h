// One radius index over the distinct RRF states of all the action memories of an NNQL Q
// memory, each state with its holders (which action holds an item of that state, and
// the item's id there): a training step asks it once for its state's neighbours in every
// action's memory, where it would ask each of the 24 memories' own indexes in turn
// (docs/PERFORMANCE.md, "Training, lever 2"). The memories share most states, so the
// distinct states are fewer than the items, and one search replaces 24.
//
// Promise: query(memory, s, radius_units, out) sets out[a], for every action a of
// `memory`, to exactly what memory.action(a)'s own index returns for that radius at that
// moment: the ids of a's items within L1 radius_units / kRrfUnit of s (vpr/rrf.h),
// ascending; the same sets as a linear scan, for memories of any size, empty ones
// included. It first takes in the items appended to the memory since its last call
// (memories only grow by appending: learning/action_memory.h); a state held by several
// actions, or twice by one, is one entry of the index with a holder per item. An index
// follows the memory it was last asked with: asked with another one, or with a memory
// that has fewer items than it took in, it starts again from that memory's items. RRF
// memories only (StateKind::Rrf; the 64-bit code memories keep their own indexes). Not
// safe from several threads (one planner's, like the neighbour cache); a copy starts
// empty and catches up on its first query.
#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "learning/action_memory.h"
#include "learning/state_index.h"

namespace amm {

class DistinctStateIndex {
 public:
  DistinctStateIndex() = default;
  DistinctStateIndex(const DistinctStateIndex&) : DistinctStateIndex() {}
  DistinctStateIndex& operator=(const DistinctStateIndex&) = delete;
  DistinctStateIndex(DistinctStateIndex&&) = default;
  DistinctStateIndex& operator=(DistinctStateIndex&&) = default;

  // out[a] = the ids of memory.action(a)'s items within the radius of s, for every
  // action a (out is resized to memory.actions()); `radius_units` is the L1 radius times
  // kRrfUnit (rrf_radius_units() of NNQL's rho). Throws std::invalid_argument for a
  // memory of 64-bit codes.
  void query(const QMemory& memory, const Rrf& s, std::int64_t radius_units,
             std::vector<std::vector<std::int32_t>>& out);

  // Takes in the items appended to `memory` since the last call (query() does this first).
  void take_in(const QMemory& memory);
  std::size_t states() const { return index_.size(); }  // distinct states
  std::size_t items() const;                            // holders: the memory's items taken in
  std::size_t bytes() const;
  void clear();  // empty, bound to no memory

 private:
  void add(std::int32_t action, std::int32_t id, const Rrf& rrf);

  struct Holder {
    std::int32_t action;
    std::int32_t id;
    std::int32_t next;  // the state's next holder in more_, or -1
  };
  const QMemory* memory_ = nullptr;  // the memory taken in (compared, never read through between calls)
  std::vector<std::size_t> taken_;   // per action: its items taken in
  InvertedRrfIndex index_;           // the distinct states; ids 0, 1, ... in the order first met
  std::vector<Holder> first_;        // per distinct state: its first holder (`next` heads the rest)
  std::vector<Holder> more_;         // the other holders, chained per state
  std::unordered_map<std::uint64_t, std::int32_t> by_hash_;  // rrf_hash -> first state of that hash
  std::vector<std::int32_t> same_hash_;                      // per state: the next state of its hash, or -1
  std::vector<std::int32_t> found_;                          // scratch: the states within the radius
};

}  // namespace amm
