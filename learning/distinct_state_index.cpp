#include "learning/distinct_state_index.h"

#include <algorithm>
#include <stdexcept>

namespace amm {

void DistinctStateIndex::clear() {
  memory_ = nullptr;
  std::vector<std::size_t>().swap(taken_);
  index_ = InvertedRrfIndex();
  std::vector<Holder>().swap(first_);
  std::vector<Holder>().swap(more_);
  std::unordered_map<std::uint64_t, std::int32_t>().swap(by_hash_);
  std::vector<std::int32_t>().swap(same_hash_);
  std::vector<std::int32_t>().swap(found_);
}

std::size_t DistinctStateIndex::items() const { return first_.size() + more_.size(); }

void DistinctStateIndex::add(std::int32_t action, std::int32_t id, const Rrf& rrf) {
  const std::uint64_t h = rrf_hash(rrf);
  const auto slot = by_hash_.try_emplace(h, -1).first;
  std::int32_t last = -1;  // the last state of this hash, to chain a new one behind
  for (std::int32_t d = slot->second; d >= 0; last = d, d = same_hash_[static_cast<std::size_t>(d)]) {
    if (index_.state(d) == rrf) {  // a state met before: one more holder
      Holder& first = first_[static_cast<std::size_t>(d)];
      more_.push_back({action, id, first.next});
      first.next = static_cast<std::int32_t>(more_.size() - 1);
      return;
    }
  }
  const std::int32_t d = index_.add(rrf);
  first_.push_back({action, id, -1});
  same_hash_.push_back(-1);
  if (last < 0) {
    slot->second = d;
  } else {
    same_hash_[static_cast<std::size_t>(last)] = d;
  }
}

void DistinctStateIndex::take_in(const QMemory& memory) {
  if (memory.kind() != StateKind::Rrf) throw std::invalid_argument("a distinct-state index holds RRF states only");
  const auto actions = static_cast<std::size_t>(memory.actions());
  bool restart = memory_ != &memory || taken_.size() != actions;
  for (std::size_t a = 0; a < actions && !restart; ++a) restart = memory.action(static_cast<int>(a)).size() < taken_[a];
  if (restart) {
    clear();
    memory_ = &memory;
    taken_.assign(actions, 0);
  }
  for (std::size_t a = 0; a < actions; ++a) {
    const ActionMemory& m = memory.action(static_cast<int>(a));
    for (std::size_t id = taken_[a]; id < m.size(); ++id) {
      add(static_cast<std::int32_t>(a), static_cast<std::int32_t>(id), m.rrfs()->state(static_cast<std::int32_t>(id)));
    }
    taken_[a] = m.size();
  }
}

void DistinctStateIndex::query(const QMemory& memory, const Rrf& s, std::int64_t radius_units,
                               std::vector<std::vector<std::int32_t>>& out) {
  take_in(memory);
  out.resize(taken_.size());
  for (auto& ids : out) ids.clear();
  index_.query(s, radius_units, found_);
  for (const std::int32_t d : found_) {
    const Holder& first = first_[static_cast<std::size_t>(d)];
    out[static_cast<std::size_t>(first.action)].push_back(first.id);
    for (std::int32_t h = first.next; h >= 0;) {
      const Holder& more = more_[static_cast<std::size_t>(h)];
      out[static_cast<std::size_t>(more.action)].push_back(more.id);
      h = more.next;
    }
  }
  // Each action's ids come in the order its states were first met by any action, not
  // always its own insertion order.
  for (auto& ids : out) {
    if (!std::is_sorted(ids.begin(), ids.end())) std::sort(ids.begin(), ids.end());
  }
}

std::size_t DistinctStateIndex::bytes() const {
  return index_.bytes() + taken_.capacity() * sizeof(std::size_t) +
         (first_.capacity() + more_.capacity()) * sizeof(Holder) +
         (same_hash_.capacity() + found_.capacity()) * sizeof(std::int32_t) +
         (by_hash_.bucket_count() > 1 ? by_hash_.bucket_count() * sizeof(void*) : 0) +  // 1: held inline
         by_hash_.size() * (sizeof(std::uint64_t) + sizeof(std::int32_t) + 2 * sizeof(void*));
}

}  // namespace amm
