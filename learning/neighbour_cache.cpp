#include "learning/neighbour_cache.h"

#include <stdexcept>

namespace amm {

NeighbourCache::NeighbourCache(StateKind kind, double radius, const NeighbourCacheDef& def)
    : kind_(kind), radius_(radius), def_(def) {}

NeighbourCache::NeighbourCache(const NeighbourCache& other) : NeighbourCache(other.kind_, other.radius_, other.def_) {}

NeighbourCache::Key NeighbourCache::key_of(const NnqlState& s) const {
  Key k;
  if (kind_ == StateKind::Code) {
    k.code = s.code;
  } else {
    k.rrf = s.rrf.entries;  // an RRF state is its RRF: codes with the same RRF share a list
  }
  k.hash = state_hash(kind_, s);
  return k;
}

void NeighbourCache::clear_lists() {
  std::unordered_map<Key, std::vector<List>, KeyHash>().swap(lists_);  // frees the buckets too
  bytes_ = 0;
  last_ = nullptr;
}

void NeighbourCache::clear() {
  clear_lists();
  distinct_.clear();
  std::vector<std::vector<std::int32_t>>().swap(shared_lists_);
}

std::vector<NeighbourCache::List>& NeighbourCache::lists_of(const NnqlState& s, std::size_t actions) {
  if (bytes_ > def_.budget_bytes) clear_lists();
  // The actions of one step ask with one state: its lists are found once (no key built).
  const bool same = last_ && (kind_ == StateKind::Code ? s.code == last_code_ : s.rrf.entries == last_rrf_);
  if (!same) {
    Key key = key_of(s);
    auto it = lists_.find(key);
    if (it == lists_.end()) {
      bytes_ += sizeof(Key) + key.rrf.capacity() * sizeof(RrfEntry) + 4 * sizeof(void*);
      it = lists_.emplace(std::move(key), std::vector<List>()).first;
    }
    last_ = &it->second;  // a node's value: stable while the map grows
    last_code_ = s.code;
    last_rrf_ = s.rrf.entries;
  }
  std::vector<List>& per_action = *last_;
  if (per_action.size() < actions) {
    bytes_ += (actions - per_action.size()) * sizeof(List);
    per_action.resize(actions);
  }
  return per_action;
}

const std::vector<std::int32_t>& NeighbourCache::bring_up_to_date(const ActionMemory& m, const NnqlState& s,
                                                                  List& list) {
  const std::size_t size = m.size();
  const std::size_t before = list.ids.capacity();
  if (!list.known || size - list.seen > def_.rescan_after) {
    ++misses_;
    m.neighbours(s, radius_, list.ids);
    list.known = true;
  } else {
    ++hits_;
    // Appended items have larger ids than every listed one: appending keeps the order.
    m.neighbours_from(s, radius_, static_cast<std::int32_t>(list.seen), list.ids);
  }
  list.seen = size;
  bytes_ += (list.ids.capacity() - before) * sizeof(std::int32_t);
  return list.ids;
}

const std::vector<std::int32_t>& NeighbourCache::neighbours(const ActionMemory& m, int action, const NnqlState& s) {
  if (!def_.enabled) {
    ++misses_;
    m.neighbours(s, radius_, uncached_);
    return uncached_;
  }
  std::vector<List>& per_action = lists_of(s, static_cast<std::size_t>(action) + 1);
  return bring_up_to_date(m, s, per_action[static_cast<std::size_t>(action)]);
}

void NeighbourCache::prepare(const QMemory& memory, const NnqlState& s, const std::vector<std::uint8_t>& actions) {
  if (!def_.enabled || !def_.shared_index || kind_ != StateKind::Rrf || !memory.fast()) return;
  const auto n = static_cast<std::size_t>(memory.actions());
  if (actions.size() < n) throw std::invalid_argument("NeighbourCache::prepare needs a flag per action");
  std::vector<List>& per_action = lists_of(s, n);
  bool lacking = false;
  for (std::size_t a = 0; a < n && !lacking; ++a) lacking = actions[a] && !per_action[a].known;
  if (!lacking) return;  // neighbours() brings each list up to date
  // One query answers for every action: the lists of s that are missing or stale are
  // all replaced (a later step at s may have other actions executable).
  ++shared_;
  distinct_.query(memory, s.rrf, rrf_radius_units(radius_), shared_lists_);
  for (std::size_t a = 0; a < n; ++a) {
    List& list = per_action[a];
    const std::size_t size = memory.action(static_cast<int>(a)).size();
    if (list.known && size - list.seen <= def_.rescan_after) continue;
    const std::size_t before = list.ids.capacity();
    list.ids.assign(shared_lists_[a].begin(), shared_lists_[a].end());
    list.seen = size;
    list.known = true;
    bytes_ += (list.ids.capacity() - before) * sizeof(std::int32_t);
  }
}

}  // namespace amm
