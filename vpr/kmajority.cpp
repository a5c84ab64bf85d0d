#include "vpr/kmajority.h"

#include <algorithm>
#include <bit>
#include <numeric>
#include <unordered_set>

#include "core/parallel.h"
#include "vpr/hamming.h"

namespace amm {

// One assignment step over all descriptors, in chunks of fixed size so the split does
// not depend on the thread count. Returns how many assignments changed.
std::size_t kmajority_assign(const std::vector<std::uint64_t>& x, const std::vector<std::uint64_t>& centres,
                             std::vector<std::int32_t>& cls, int threads) {
  constexpr std::size_t kChunk = 512;
  const std::size_t n = x.size();
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<std::size_t> changed(chunks, 0);
  const PopcountPath path = best_popcount_path();
  parallel_for(chunks, threads, [&](std::size_t c) {
    const std::size_t end = std::min(n, (c + 1) * kChunk);
    std::size_t ch = 0;
    for (std::size_t i = c * kChunk; i < end; ++i) {
      const NearestCode nc = nearest_code(x[i], centres.data(), centres.size(), path);
      ch += nc.index != cls[i];
      cls[i] = nc.index;
    }
    changed[c] = ch;
  });
  return std::accumulate(changed.begin(), changed.end(), std::size_t{0});
}

// Per-bit majority of each non-empty cluster; a bit set in exactly half of the members
// keeps the centre's previous value. Returns the member count of each cluster.
std::vector<std::uint32_t> kmajority_update(const std::vector<std::uint64_t>& x, const std::vector<std::int32_t>& cls,
                                            std::vector<std::uint64_t>& centres) {
  const std::size_t k = centres.size();
  std::vector<std::uint32_t> size(k, 0), ones(k * 64, 0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const std::size_t c = static_cast<std::size_t>(cls[i]);
    ++size[c];
    std::uint32_t* o = &ones[c * 64];
    for (std::uint64_t v = x[i]; v; v &= v - 1) ++o[std::countr_zero(v)];
  }
  for (std::size_t c = 0; c < k; ++c) {
    if (size[c] == 0) continue;
    std::uint64_t code = 0;
    for (int b = 0; b < 64; ++b) {
      const std::uint64_t twice = 2ull * ones[c * 64 + static_cast<std::size_t>(b)];
      const bool bit = twice > size[c] || (twice == size[c] && ((centres[c] >> b) & 1u));
      code |= std::uint64_t{bit} << b;
    }
    centres[c] = code;
  }
  return size;
}

// Empty clusters, in ascending index order, each take a descriptor that is far from its
// own (updated) centre: candidates in order of decreasing distance, ties by smallest
// descriptor index, skipping descriptors at distance 0, descriptors whose code already
// is a centre, and descriptors that are the last remaining member of their cluster. The
// empty cluster's centre becomes that descriptor's code. With no candidate left the
// cluster keeps its old centre (counted as `unfilled`).
KMajorityReseed kmajority_reseed(const std::vector<std::uint64_t>& x, const std::vector<std::int32_t>& cls,
                                 std::vector<std::uint32_t> remaining, std::vector<std::uint64_t>& centres) {
  KMajorityReseed out;
  const std::size_t k = centres.size();
  std::vector<std::size_t> empty;
  for (std::size_t c = 0; c < k; ++c)
    if (remaining[c] == 0) empty.push_back(c);
  if (empty.empty()) return out;
  const std::size_t n = x.size();
  std::vector<std::uint8_t> dist(n);
  std::vector<std::size_t> count(66, 0);
  for (std::size_t i = 0; i < n; ++i) {
    dist[i] = static_cast<std::uint8_t>(std::popcount(x[i] ^ centres[static_cast<std::size_t>(cls[i])]));
    ++count[64 - dist[i] + 1];
  }
  // Counting sort by distance, descending; stable in the descriptor index.
  for (std::size_t b = 1; b < count.size(); ++b) count[b] += count[b - 1];
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[count[64 - dist[i]]++] = i;
  std::unordered_set<std::uint64_t> present;
  present.reserve(k * 2);
  for (std::size_t c = 0; c < k; ++c)
    if (remaining[c] > 0) present.insert(centres[c]);
  std::size_t cursor = 0;
  for (const std::size_t e : empty) {
    bool filled = false;
    while (cursor < n) {
      const std::size_t i = order[cursor++];
      if (dist[i] == 0) {
        cursor = n;
        break;
      }
      const std::size_t from = static_cast<std::size_t>(cls[i]);
      if (remaining[from] < 2 || present.count(x[i])) continue;
      --remaining[from];
      centres[e] = x[i];
      present.insert(x[i]);
      filled = true;
      break;
    }
    if (filled) {
      ++out.reseeded;
    } else {
      ++out.unfilled;
    }
  }
  return out;
}

}  // namespace amm
