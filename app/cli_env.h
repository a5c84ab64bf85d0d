// Parsing of the command line's environment and pose arguments.
#pragma once

#include <string>

#include "config/scenario.h"
#include "core/error.h"
#include "sim/environment.h"
#include "sim/range_finder.h"

namespace amm {

// Bad command-line usage (exit 2, core/error.h).
struct UsageError : InputError {
  using InputError::InputError;
};

// "prototype", "train:K", "test:K" or "source:K" (the a-priori map of test environment K).
struct EnvRef {
  enum Kind { Prototype, Train, Test, Source } kind = Prototype;
  int index = 0;
};
// `flag` names the option in messages.
EnvRef parse_env_ref(const std::string& text, const DomainShiftDef& def, const std::string& flag = "--env");
PoleMap resolve_env(const EnvironmentSet& set, const EnvRef& ref);

// "X,Y,THETA_DEG" (theta in degrees).
Pose2 parse_pose(const std::string& text);

// One ORF scan of `map` from `pose` with the scenario's sensor (noise and dropout drawn
// from the stream (seed, "cli-scan", 0)); UsageError when the pose is inside a pole.
Scan scan_at(const Scenario& s, const LayoutDef& layout, const PoleMap& map, const Pose2& pose);

// The layout named `name`, or the scenario's first layout when `name` is empty.
const LayoutDef& pick_layout(const Scenario& s, const std::string& name);

}  // namespace amm
