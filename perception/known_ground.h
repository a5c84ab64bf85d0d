// What of the ground around the robot its own local map knows: the lattice of `cell`-metre
// cells that frontier exploration and NNQL's new-ground feature read (docs/DESIGN.md,
// "Reference policies" and "NNQL: a state that shows new ground").
//
// Promise: a cell is a landmark cell when a landmark of the local map lies in it, else
// free when one of a 3 x 3 lattice of points in it (at 1/6, 3/6, 5/6 of the cell on each
// axis) is swept free space, else unknown; a frontier cell is a free cell with an
// unknown 4-neighbour. Cell states are memoised for the object's life, so one object
// serves one decision (the map must not change while it is used). unknown_along() is the
// distance along a ray to its first unknown cell, sampled every cell / 4 metres: the same
// answer as testing the cells of those sample points one by one (the reference in
// tests/perception/known_ground_test.cpp).
#pragma once

#include <cstdint>
#include <unordered_map>
#include <unordered_set>

#include "core/geometry.h"

namespace amm {

class LocalMap;
class FreeGrid;

enum class GroundCell : std::uint8_t { Unknown = 1, Free = 2, Landmark = 3 };

class KnownGround {
 public:
  // Throws std::invalid_argument unless cell is positive and finite.
  KnownGround(const LocalMap& map, double cell);
  double cell() const { return cell_; }
  std::int64_t cell_of(double v) const;  // floor(v / cell)
  Vec2 centre(std::int64_t x, std::int64_t y) const;
  GroundCell state(std::int64_t x, std::int64_t y);
  bool frontier(std::int64_t x, std::int64_t y);
  // The distance s from p along the unit vector dir of the first sample point p + s dir
  // (s = 0, cell/4, 2 cell/4, ... while s <= max) whose cell is unknown; +infinity when
  // there is none.
  double unknown_along(Vec2 p, Vec2 dir, double max);

 private:
  const FreeGrid* free_;
  double cell_;
  std::unordered_map<std::int64_t, GroundCell> known_;
  std::unordered_set<std::int64_t> landmark_cells_;
};

}  // namespace amm
