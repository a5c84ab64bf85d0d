// The known-ground cell rule and the ray to the first unknown cell straight from their
// words (perception/known_ground.h): a loop over the landmarks, plain FreeGrid::is_free,
// every sample point tested; the references of KnownGround and the NNQL ground feature.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "perception/known_ground.h"
#include "perception/local_map.h"

namespace amm::test {

inline GroundCell brute_ground_cell(const LocalMap& map, double cell, std::int64_t x, std::int64_t y) {
  const auto fl = [cell](double v) { return static_cast<std::int64_t>(std::floor(v / cell)); };
  for (const Landmark& l : map.landmarks())
    if (fl(l.pos.x) == x && fl(l.pos.y) == y) return GroundCell::Landmark;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      if (map.free_space().is_free({(static_cast<double>(x) + (1 + 2 * a) / 6.0) * cell,
                                    (static_cast<double>(y) + (1 + 2 * b) / 6.0) * cell}))
        return GroundCell::Free;
  return GroundCell::Unknown;
}

inline double brute_unknown_along(const LocalMap& map, double cell, Vec2 p, Vec2 dir, double max) {
  const auto fl = [cell](double v) { return static_cast<std::int64_t>(std::floor(v / cell)); };
  for (long k = 0; static_cast<double>(k) * cell / 4 <= max; ++k) {
    const double s = static_cast<double>(k) * cell / 4;
    const Vec2 q = p + dir * s;
    if (brute_ground_cell(map, cell, fl(q.x), fl(q.y)) == GroundCell::Unknown) return s;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace amm::test
