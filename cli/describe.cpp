// `amm describe`: the ICS and local map descriptor of one scan, as JSON.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "app/cli_env.h"
#include "cli/command.h"
#include "core/error.h"
#include "core/geometry.h"
#include "core/text.h"
#include "experiment/experiment.h"
#include "perception/perception.h"
#include "sim/range_finder.h"

namespace amm::cli {

namespace {

namespace fs = std::filesystem;

IcsMode parse_ics_mode(const std::string& text) {
  for (IcsMode m : {IcsMode::None, IcsMode::Axis, IcsMode::AxisOrigin}) {
    if (text == ics_mode_name(m)) return m;
  }
  throw UsageError("--ics: expected none, axis or axis+origin, got '" + text + "'");
}

int cmd_describe(const std::string& scenario, const std::string& env, const std::string& pose_text,
                 const std::string& layout, const std::string& ics, const Common& c) {
  const Scenario s = load(scenario, c);
  const LayoutDef& l = pick_layout(s, layout);
  const EnvRef ref = parse_env_ref(env, s.domain_shift);
  const Pose2 pose = parse_pose(pose_text);
  const IcsMode mode = parse_ics_mode(ics);
  const Scan scan = scan_at(s, l, resolve_env(make_environment_set(s, l), ref), pose);
  // A fresh local map: the odometry frame is the pose itself.
  Perception perception(s.episode_setup(l, mode).perception);
  perception.update(scan, Pose2{});
  const Pose2 frame = pose.compose(perception.frame());
  double axis = std::fmod(rad2deg(frame.theta), 180.0);
  if (axis < 0) axis += 180.0;
  if (axis >= 180.0) axis -= 180.0;
  char code[24];
  std::snprintf(code, sizeof code, "0x%016llx", static_cast<unsigned long long>(perception.code()));
  std::cout << "{\"origin\":[" << format_fixed(frame.p.x) << "," << format_fixed(frame.p.y)
            << "],\"axis_deg\":" << format_fixed(axis) << ",\"landmarks\":" << perception.local_map().landmarks().size()
            << ",\"code\":\"" << code << "\"}\n";
  return 0;
}

}  // namespace

Command add_describe(CLI::App& app, Common& c) {
  auto a = std::make_shared<EnvArgs>();
  Command cmd;
  cmd.app = app.add_subcommand("describe", "ICS and local map descriptor of one scan at a pose, as JSON");
  cmd.app->add_option("scenario", a->scenario, "Scenario file")->required();
  cmd.app->add_option("--env", a->env, "prototype, train:K, test:K or source:K")->capture_default_str();
  cmd.app->add_option("--pose", a->pose, "X,Y,THETA_DEG in the world frame")->required();
  cmd.app->add_option("--ics", a->ics, "none, axis or axis+origin")->capture_default_str();
  cmd.app->add_option("--layout", a->layout, "Layout name (default: the scenario's first)");
  add_common(cmd.app, c);
  cmd.run = [a, &c](Executor&) { return cmd_describe(a->scenario, a->env, a->pose, a->layout, a->ics, c); };
  cmd.prints_when_complete = true;
  return cmd;
}

}  // namespace amm::cli
