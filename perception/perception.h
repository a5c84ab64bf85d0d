// The agent's perception pipeline: scans -> local map -> ICS -> LMD code.
//
// Promise: everything is in the local-map frame (the odometry frame; registered under
// local_map.registration = scan_to_map) and built from scans and odometry only.
// update() adds one scan; frame() is the ICS (or the robot's frame for mode none) at the
// latest pose; code() is the 64-bit descriptor in that frame. Used by episodes (one per
// episode, cleared at its start) and by `amm describe`.
#pragma once

#include <cstdint>

#include "perception/descriptor.h"
#include "perception/ics.h"
#include "perception/local_map.h"

namespace amm {

struct PerceptionDef {
  LocalMapDef local_map;
  IcsDef ics;
  DescriptorDef descriptor;
  void validate() const;  // each part's
};

class Perception {
 public:
  explicit Perception(const PerceptionDef& def);  // def.validate() first
  void clear();
  void update(const Scan& scan, const Pose2& odometry);

  const LocalMap& local_map() const { return map_; }
  // The robot's pose in the local-map frame: the odometry pose, or under
  // local_map.registration = scan_to_map the registered one.
  const Pose2& robot() const { return robot_; }
  const Pose2& frame() const { return frame_; }
  std::uint64_t code() const { return code_; }
  const DescriptorEncoder& encoder() const { return encoder_; }
  const PerceptionDef& def() const { return def_; }

 private:
  PerceptionDef def_;
  LocalMap map_;
  DescriptorEncoder encoder_;
  Pose2 robot_, frame_;
  std::uint64_t code_ = 0;
};

}  // namespace amm
