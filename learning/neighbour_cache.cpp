#include "learning/neighbour_cache.h"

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

void NeighbourCache::clear() {
  std::unordered_map<Key, std::vector<List>, KeyHash>().swap(lists_);  // frees the buckets too
  bytes_ = 0;
  last_ = nullptr;
}

const std::vector<std::int32_t>& NeighbourCache::neighbours(const ActionMemory& m, int action, const NnqlState& s) {
  if (!def_.enabled) {
    ++misses_;
    m.neighbours(s, radius_, uncached_);
    return uncached_;
  }
  if (bytes_ > def_.budget_bytes) clear();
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
  if (per_action.size() <= static_cast<std::size_t>(action)) {
    bytes_ += (static_cast<std::size_t>(action) + 1 - per_action.size()) * sizeof(List);
    per_action.resize(static_cast<std::size_t>(action) + 1);
  }
  List& list = per_action[static_cast<std::size_t>(action)];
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

}  // namespace amm
