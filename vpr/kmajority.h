// The steps of binary k-majority clustering (used by build_place_classes; public so
// that each rule can be tested by hand).
//
// Promise: kmajority_assign() gives each descriptor its nearest centre by Hamming
// distance, ties to the smallest index, the same for any thread count.
// kmajority_update() sets each non-empty cluster's centre to the per-bit majority of its
// members; a bit set in exactly half of them keeps the centre's previous value.
// kmajority_reseed() gives every empty cluster, in ascending index order, the code of a
// descriptor far from its own centre (rule below); nothing else changes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace amm {

// cls[i] = nearest centre of x[i]; returns how many entries of cls changed.
std::size_t kmajority_assign(const std::vector<std::uint64_t>& x, const std::vector<std::uint64_t>& centres,
                             std::vector<std::int32_t>& cls, int threads);

// Returns the member count of each cluster (0 = empty; its centre is left as it was).
std::vector<std::uint32_t> kmajority_update(const std::vector<std::uint64_t>& x, const std::vector<std::int32_t>& cls,
                                            std::vector<std::uint64_t>& centres);

struct KMajorityReseed {
  int reseeded = 0;  // empty clusters given a new centre
  int unfilled = 0;  // empty clusters left with their old centre (no candidate)
};

// `sizes` from kmajority_update, `centres` updated. Candidates are the descriptors in
// order of decreasing distance to their own centre, ties by smallest descriptor index;
// a candidate is skipped when its distance is 0, when its code already is a centre (of
// a non-empty cluster or one re-seeded before), or when it is the last remaining member
// of its cluster. Each empty cluster takes the next candidate.
KMajorityReseed kmajority_reseed(const std::vector<std::uint64_t>& x, const std::vector<std::int32_t>& cls,
                                 std::vector<std::uint32_t> sizes, std::vector<std::uint64_t>& centres);

}  // namespace amm
