#include "perception/perception.h"

#include "core/def_check.h"

namespace amm {

void PerceptionDef::validate() const {
  local_map.validate();
  ics.validate();
  descriptor.validate();
}

Perception::Perception(const PerceptionDef& def)
    : def_(validated(def)), map_(def.local_map), encoder_(def.descriptor) {}

void Perception::clear() {
  map_.clear();
  robot_ = frame_ = Pose2{};
  code_ = 0;
}

void Perception::update(const Scan& scan, const Pose2& odometry) {
  map_.add_scan(scan, odometry);
  robot_ = map_.robot();  // the odometry pose, or the registered one (scan_to_map)
  frame_ = compute_ics(map_, robot_, def_.ics);
  code_ = encoder_.encode(map_, frame_);
}

}  // namespace amm
