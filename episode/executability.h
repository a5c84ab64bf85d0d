// Which actions are executable from a pose: the simulator's rule (docs/DESIGN.md,
// "Episodes"), in one place for the episode and for the planners that simulate moves
// (the look-ahead oracle).
//
// Promise: mark_executable() sets, for every action, its destination from `pose` in
// `frame` (ActionSet::destination) and whether it is executable there: the destination
// is collision-free (World::is_free) and a pole flagged in `detected` lies within
// `range` of it. It returns the number of executable actions. It reads no randomness,
// and the episode's own decisions are exactly this function (episode/episode.cpp).
#pragma once

#include <cstdint>
#include <vector>

#include "core/geometry.h"
#include "episode/action_set.h"
#include "sim/world.h"

namespace amm {

// Buffers mark_executable() reuses between calls (no meaning of their own).
struct ExecutabilityScratch {
  std::vector<int> near;
  std::vector<Vec2> near_detected;
};

int mark_executable(const World& world, const ActionSet& actions, double range, const Pose2& pose, const Pose2& frame,
                    const std::vector<std::uint8_t>& detected, std::vector<std::uint8_t>& executable,
                    std::vector<Pose2>& destinations, ExecutabilityScratch& scratch);

// The same rule with World::is_free(p) answered by `is_free(p)` (a planner's memo of
// it, which must give the world's answers): mark_executable() is this with the world's.
template <class IsFree>
int mark_executable_with(const World& world, const ActionSet& actions, double range, const Pose2& pose,
                         const Pose2& frame, const std::vector<std::uint8_t>& detected,
                         std::vector<std::uint8_t>& executable, std::vector<Pose2>& destinations,
                         ExecutabilityScratch& scratch, IsFree&& is_free) {
  executable.resize(static_cast<std::size_t>(actions.size()));
  destinations.resize(static_cast<std::size_t>(actions.size()));
  // Detected poles that could be within range of some destination.
  world.poles_near(pose.p, actions.reach() + range, scratch.near, /*sorted=*/false);
  std::vector<Vec2>& near_detected = scratch.near_detected;
  near_detected.clear();
  for (const int id : scratch.near) {
    if (detected[static_cast<std::size_t>(id)]) near_detected.push_back(world.pole(id));
  }
  int count = 0;
  for (int a = 0; a < actions.size(); ++a) {
    const Pose2 dest = actions.destination(pose, frame, a);
    destinations[static_cast<std::size_t>(a)] = dest;
    bool sees = false;
    for (const Vec2& q : near_detected) {
      if ((q - dest.p).norm2() <= range * range) {
        sees = true;
        break;
      }
    }
    const bool ok = sees && is_free(dest.p);
    executable[static_cast<std::size_t>(a)] = ok;
    count += ok;
  }
  return count;
}

}  // namespace amm
