#include "episode/executability.h"

namespace amm {

int mark_executable(const World& world, const ActionSet& actions, double range, const Pose2& pose, const Pose2& frame,
                    const std::vector<std::uint8_t>& detected, std::vector<std::uint8_t>& executable,
                    std::vector<Pose2>& destinations, ExecutabilityScratch& scratch) {
  return mark_executable_with(world, actions, range, pose, frame, detected, executable, destinations, scratch,
                              [&world](Vec2 p) { return world.is_free(p); });
}

}  // namespace amm
