#include "sim/pole_map.h"

#include <algorithm>
#include <cstring>

namespace amm {

std::vector<Vec2> PoleMap::positions() const {
  std::vector<Vec2> out;
  out.reserve(poles.size());
  for (const Pole& p : poles) out.push_back(p.pos());
  return out;
}

Box PoleMap::bounds() const {
  if (poles.empty()) return {};
  Box b{{poles[0].x, poles[0].y}, {poles[0].x, poles[0].y}};
  for (const Pole& p : poles) {
    b.lo.x = std::min<double>(b.lo.x, p.x);
    b.lo.y = std::min<double>(b.lo.y, p.y);
    b.hi.x = std::max<double>(b.hi.x, p.x);
    b.hi.y = std::max<double>(b.hi.y, p.y);
  }
  return b;
}

std::uint64_t PoleMap::hash() const {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  auto mix = [&h](std::uint32_t v) {
    for (int i = 0; i < 4; ++i) {
      h ^= (v >> (8 * i)) & 0xff;
      h *= 0x100000001b3ULL;
    }
  };
  mix(static_cast<std::uint32_t>(poles.size()));
  for (const Pole& p : poles) {
    std::uint32_t bx, by;
    std::memcpy(&bx, &p.x, 4);
    std::memcpy(&by, &p.y, 4);
    mix(bx);
    mix(by);
  }
  return h;
}

}  // namespace amm
