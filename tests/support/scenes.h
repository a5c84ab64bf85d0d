// Shared scenes of the tests: the generated layout types and their prototypes.
#pragma once

#include <cstdint>

#include "core/rng.h"
#include "sim/layout.h"
#include "sim/pole_map.h"
#include "sim/range_finder.h"
#include "sim/world.h"

namespace amm::test {

// The layout types a scenario can generate (not `file`), in the order the tests loop.
inline constexpr LayoutType kGeneratedLayouts[] = {LayoutType::Circular, LayoutType::Road, LayoutType::Rectangular};

// The prototype of a default layout of type `t`, drawn from Rng(seed).
inline PoleMap prototype_map(LayoutType t, std::uint64_t seed) {
  LayoutDef d;
  d.type = t;
  Rng rng(seed);
  return make_prototype(d, rng);
}

// A noise-free scan of the default range finder at `pose` (world frame).
inline Scan scan_at(const PoleMap& map, const Pose2& pose) {
  World world(map, WorldDef{});
  const RangeFinder orf(RangeFinderDef{});
  Scan s;
  orf.cast(world, pose, s);
  return s;
}

}  // namespace amm::test
