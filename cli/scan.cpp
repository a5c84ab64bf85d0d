// `amm scan`: one ORF scan as CSV.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "app/cli_env.h"
#include "cli/command.h"
#include "core/geometry.h"
#include "core/text.h"
#include "experiment/experiment.h"
#include "sim/range_finder.h"

namespace amm::cli {

namespace {

namespace fs = std::filesystem;

int cmd_scan(const std::string& scenario, const std::string& env, const std::string& pose_text,
             const std::string& layout, const Common& c) {
  const Scenario s = load(scenario, c);
  const LayoutDef& l = pick_layout(s, layout);
  const EnvRef ref = parse_env_ref(env, s.domain_shift);
  const Pose2 pose = parse_pose(pose_text);
  const Scan scan = scan_at(s, l, resolve_env(make_environment_set(s, l), ref), pose);
  std::string out = "ray,angle_deg,range,hit_x,hit_y,pole\n";
  for (int k = 0; k < scan.rays(); ++k) {
    const Vec2 e = scan.end_point(k);
    out += std::to_string(k) + "," + format_fixed(rad2deg(scan.angle(k))) + "," +
           format_fixed(scan.range[static_cast<std::size_t>(k)]) + "," + format_fixed(e.x) + "," + format_fixed(e.y) +
           "," + std::to_string(scan.pole[static_cast<std::size_t>(k)]) + "\n";
  }
  std::cout << out;
  return 0;
}

}  // namespace

Command add_scan(CLI::App& app, Common& c) {
  auto a = std::make_shared<EnvArgs>();
  Command cmd;
  cmd.app = app.add_subcommand("scan", "One ORF scan as CSV (ray,angle_deg,range,hit_x,hit_y,pole)");
  cmd.app->add_option("scenario", a->scenario, "Scenario file")->required();
  cmd.app->add_option("--env", a->env, "prototype, train:K, test:K or source:K")->capture_default_str();
  cmd.app->add_option("--pose", a->pose, "X,Y,THETA_DEG in the world frame")->required();
  cmd.app->add_option("--layout", a->layout, "Layout name (default: the scenario's first)");
  add_common(cmd.app, c);
  cmd.run = [a, &c](Executor&) { return cmd_scan(a->scenario, a->env, a->pose, a->layout, c); };
  cmd.prints_when_complete = true;
  return cmd;
}

}  // namespace amm::cli
