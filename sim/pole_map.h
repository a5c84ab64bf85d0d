// A landmark map: the poles of one environment, stored compactly.
//
// Promise: a pole's id is its index in `poles`; 8 bytes a pole (two floats), so 1,000
// road environments of ~2,000 poles take ~16 MB. Positions are exact to ~0.1 mm at
// 1 km from the origin, far below the ORF's resolution.
#pragma once

#include <cstdint>
#include <vector>

#include "core/geometry.h"

namespace amm {

struct Pole {
  float x = 0, y = 0;
  Vec2 pos() const { return {x, y}; }
  bool operator==(const Pole&) const = default;
};

struct PoleMap {
  std::vector<Pole> poles;

  std::size_t size() const { return poles.size(); }
  bool empty() const { return poles.empty(); }
  // Bounding box of the poles (an empty map gives a zero box at the origin).
  Box bounds() const;
  // Order-sensitive 64-bit hash of the exact bytes (for determinism tests).
  std::uint64_t hash() const;
  std::vector<Vec2> positions() const;  // of poles[0..size), in order
  std::size_t bytes() const { return poles.capacity() * sizeof(Pole) + sizeof(*this); }
};

}  // namespace amm
