#include "perception/known_ground.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "perception/local_map.h"

namespace amm {

namespace {
std::int64_t cell_key(std::int64_t x, std::int64_t y) { return (x << 32) ^ (y & 0xffffffff); }
}  // namespace

KnownGround::KnownGround(const LocalMap& map, double cell) : free_(&map.free_space()), cell_(cell) {
  if (!(cell > 0) || !std::isfinite(cell)) throw std::invalid_argument("KnownGround: cell must be positive and finite");
  for (const Landmark& l : map.landmarks()) landmark_cells_.insert(cell_key(cell_of(l.pos.x), cell_of(l.pos.y)));
}

std::int64_t KnownGround::cell_of(double v) const { return static_cast<std::int64_t>(std::floor(v / cell_)); }

Vec2 KnownGround::centre(std::int64_t x, std::int64_t y) const {
  return {(static_cast<double>(x) + 0.5) * cell_, (static_cast<double>(y) + 0.5) * cell_};
}

GroundCell KnownGround::state(std::int64_t x, std::int64_t y) {
  const std::int64_t key = cell_key(x, y);
  const auto it = known_.find(key);
  if (it != known_.end()) return it->second;
  GroundCell s = GroundCell::Unknown;
  if (landmark_cells_.count(key)) {
    s = GroundCell::Landmark;
  } else {
    FreeGrid::Reader free_space(*free_);
    for (int a = 0; a < 3 && s == GroundCell::Unknown; ++a) {
      for (int b = 0; b < 3; ++b) {
        const Vec2 p{(static_cast<double>(x) + (1 + 2 * a) / 6.0) * cell_,
                     (static_cast<double>(y) + (1 + 2 * b) / 6.0) * cell_};
        if (free_space.is_free(p)) {
          s = GroundCell::Free;
          break;
        }
      }
    }
  }
  known_.emplace(key, s);
  return s;
}

bool KnownGround::frontier(std::int64_t x, std::int64_t y) {
  return state(x, y) == GroundCell::Free &&
         (state(x + 1, y) == GroundCell::Unknown || state(x - 1, y) == GroundCell::Unknown ||
          state(x, y + 1) == GroundCell::Unknown || state(x, y - 1) == GroundCell::Unknown);
}

double KnownGround::unknown_along(Vec2 p, Vec2 dir, double max) {
  const double step = cell_ / 4;
  std::int64_t last_x = 0, last_y = 0;
  bool have_last = false;
  for (long k = 0;; ++k) {
    const double s = static_cast<double>(k) * step;
    if (!(s <= max)) break;
    const Vec2 q = p + dir * s;
    const std::int64_t x = cell_of(q.x), y = cell_of(q.y);
    if (have_last && x == last_x && y == last_y) continue;  // the same cell: the same answer
    have_last = true;
    last_x = x;
    last_y = y;
    if (state(x, y) == GroundCell::Unknown) return s;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace amm
