#include "app/cli_env.h"

#include <cmath>

#include "core/text.h"
#include "sim/world.h"

namespace amm {

EnvRef parse_env_ref(const std::string& text, const DomainShiftDef& def, const std::string& flag) {
  if (text == "prototype") return {EnvRef::Prototype, 0};
  const auto colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  EnvRef ref;
  int limit = 0;
  if (kind == "train") {
    ref.kind = EnvRef::Train;
    limit = def.train_environments;
  } else if (kind == "test" || kind == "source") {
    ref.kind = kind == "test" ? EnvRef::Test : EnvRef::Source;
    limit = def.test_environments;
  } else {
    throw UsageError(flag + ": expected prototype, train:K, test:K or source:K, got '" + one_line(text, 200) + "'");
  }
  const auto k = colon == std::string::npos ? std::nullopt : parse_int(text.substr(colon + 1));
  if (!k || *k < 0 || *k >= limit) {
    throw UsageError(flag + " " + one_line(text, 200) + ": K must be an integer in [0, " + std::to_string(limit - 1) +
                     "]");
  }
  ref.index = static_cast<int>(*k);
  return ref;
}

PoleMap resolve_env(const EnvironmentSet& set, const EnvRef& ref) {
  switch (ref.kind) {
    case EnvRef::Prototype: return set.prototype();
    case EnvRef::Train: return set.train(ref.index).map;
    case EnvRef::Test: return set.test(ref.index).map;
    case EnvRef::Source: return set.train(set.test_source(ref.index)).map;
  }
  return {};
}

Pose2 parse_pose(const std::string& text) {
  const auto parts = split(text, ',');
  if (parts.size() == 3) {
    const auto x = parse_double(parts[0]), y = parse_double(parts[1]), th = parse_double(parts[2]);
    if (x && y && th) {
      // The coordinate limit of every layout and pole file (docs/RELIABILITY.md).
      if (std::fabs(*x) > kMaxPoleCoordinate || std::fabs(*y) > kMaxPoleCoordinate)
        throw UsageError(
            "--pose: X and Y must lie within |v| <= 100000 m (the coordinate limit of every layout), "
            "got '" +
            text + "'");
      return {{*x, *y}, wrap_angle(deg2rad(*th))};
    }
  }
  throw UsageError("--pose: expected X,Y,THETA_DEG (three numbers), got '" + text + "'");
}

Scan scan_at(const Scenario& s, const LayoutDef& layout, const PoleMap& map, const Pose2& pose) {
  World world(map, s.world_def(layout));
  std::vector<int> inside;
  world.poles_near(pose.p, layout.pole_radius, inside);
  if (!inside.empty()) throw UsageError("--pose lies inside pole " + std::to_string(inside.front()));
  world.set_robot(pose);
  const RangeFinder orf(s.robot.orf);
  Scan scan;
  orf.cast(world, pose, scan);
  Rng rng = Rng::stream(s.seed, "cli-scan", 0);
  orf.corrupt(scan, rng);
  return scan;
}

const LayoutDef& pick_layout(const Scenario& s, const std::string& name) {
  if (name.empty()) return s.layouts.front();
  std::string names;
  for (const LayoutDef& l : s.layouts) {
    if (l.name == name) return l;
    names += (names.empty() ? "" : ", ") + l.name;
  }
  throw UsageError("--layout: no layout '" + name + "' in the scenario (it has: " + names + ")");
}

}  // namespace amm
