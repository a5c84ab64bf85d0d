#include "learning/ground_feature.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>

#include "core/binary_io.h"
#include "core/rng.h"
#include "episode/episode.h"
#include "learning/model.h"
#include "perception/perception.h"
#include "tests/support/episodes.h"
#include "tests/support/ground.h"
#include "tests/support/scenes.h"

using namespace amm;
using namespace amm::test;

namespace {

// The feature from its words (learning/ground_feature.h), on the brute-force ray.
int brute_feature(const NnqlDef& def, const LocalMap& map, const Pose2& robot, const Pose2& frame) {
  if (def.ground == NnqlGround::None) return 0;
  const double theta = def.ground == NnqlGround::Axis ? frame.theta : robot.theta;
  const Vec2 dir{std::cos(theta), std::sin(theta)};
  const double ahead = brute_unknown_along(map, kGroundCell, robot.p, dir, kGroundSearch);
  const double behind = brute_unknown_along(map, kGroundCell, robot.p, dir * -1.0, kGroundSearch);
  const double r = def.ground_range;
  if (def.ground != NnqlGround::AheadBehind) return ahead <= r ? 0 : ahead <= behind ? 1 : 2;
  const auto bin = [r](double d) { return d <= r ? 0 : d <= 3 * r ? 1 : 2; };
  return 3 * bin(ahead) + bin(behind);
}

NnqlDef ground_def(NnqlGround g, double range = 20) {
  NnqlDef def;
  def.ground = g;
  def.ground_range = range;
  return def;
}

// Scans every 10 m along a row of poles on the x axis, heading +x (odometry = truth).
LocalMap walked_row(double to) {
  PoleMap poles;
  for (int i = -20; i <= 80; ++i) poles.poles.push_back({static_cast<float>(i * 2.0), 3.0f});
  LocalMap map;
  for (double x = 0; x <= to; x += 10) map.add_scan(scan_at(poles, {{x, 0}, 0}), {{x, 0}, 0});
  return map;
}

}  // namespace

// On a walked row, where the robot faces and where it stands decide the values.
TEST(GroundFeature, ValuesOnAWalkedRow) {
  const LocalMap map = walked_row(30);  // swept from about -10 to 40 m
  const NnqlDef ahead = ground_def(NnqlGround::Ahead), both = ground_def(NnqlGround::AheadBehind);
  const double pi = std::numbers::pi;
  const Pose2 at_end{{30, 0}, 0}, turned{{30, 0}, pi}, middle_back{{22, 0}, pi}, middle_on{{18, 0}, 0};
  EXPECT_EQ(ground_feature(ahead, map, at_end, at_end), 0);  // new ground 10 m ahead
  EXPECT_EQ(ground_feature(ahead, map, turned, turned), 2);  // 40 m of seen ground ahead, new ground 10 m behind
  EXPECT_EQ(ground_feature(ahead, map, middle_back, middle_back), 2);  // 32 m ahead, 18 m behind
  EXPECT_EQ(ground_feature(ahead, map, middle_on, middle_on), 1);      // 22 m ahead, 28 m behind
  EXPECT_EQ(ground_feature(both, map, at_end, at_end), 3 * 0 + 1);
  EXPECT_EQ(ground_feature(both, map, middle_on, middle_on), 3 * 1 + 1);
  EXPECT_EQ(ground_feature(both, map, middle_back, middle_back), 3 * 1 + 0);
  EXPECT_EQ(ground_feature(ground_def(NnqlGround::None), map, at_end, at_end), 0);
  for (const Pose2& p : {at_end, turned, middle_back, middle_on}) {
    EXPECT_EQ(ground_feature(ahead, map, p, p), brute_feature(ahead, map, p, p));
    EXPECT_EQ(ground_feature(both, map, p, p), brute_feature(both, map, p, p));
  }
  // `axis` reads the frame's heading, not the robot's: a robot that just moved diagonally
  // off the row (heading 45 degrees, unknown ground 14 m ahead) with the frame along it.
  const NnqlDef axis = ground_def(NnqlGround::Axis);
  const Pose2 diagonal{{18, 0}, pi / 4}, along{{0, 0}, 0};
  EXPECT_EQ(ground_feature(ahead, map, diagonal, along), 0);
  EXPECT_EQ(ground_feature(axis, map, diagonal, along), 1);
  EXPECT_EQ(ground_feature(axis, map, diagonal, Pose2{{0, 0}, pi}), 2);
  EXPECT_EQ(ground_feature(axis, map, diagonal, along), brute_feature(axis, map, diagonal, along));
  // A wider range turns "seen ground ahead" into "new ground within range".
  EXPECT_EQ(ground_feature(ground_def(NnqlGround::Ahead, 30), map, middle_on, middle_on), 0);
}

// Over whole episodes of every layout, the planner's state carries the feature of the
// context's own perception, by brute force, and the feature takes several values.
TEST(GroundFeature, NnqlStatesCarryTheFeatureOfTheirPerception) {
  for (NnqlGround g : {NnqlGround::Ahead, NnqlGround::AheadBehind, NnqlGround::Axis}) {
    for (LayoutType t : kGeneratedLayouts) {
      const PoleMap map = prototype_map(t, 9);
      const EpisodeSetup setup = episode_setup(25, IcsMode::AxisOrigin);
      const NnqlDef def = ground_def(g);
      NnqlPlanner nnql("lmd_code", def, StateKind::Code, 24, nullptr);
      nnql.set_training(true, 0);
      std::set<int> values;
      Checked checked(nnql, [&](const PlanContext& ctx, int) {
        ASSERT_NE(ctx.perception, nullptr);
        const int v = nnql.state_of(ctx).ground;
        EXPECT_EQ(v, brute_feature(def, ctx.perception->local_map(), ctx.perception->robot(), ctx.perception->frame()))
            << layout_type_name(t) << " step " << ctx.step;
        EXPECT_GE(v, 0);
        EXPECT_LT(v, ground_values(g));
        values.insert(v);
      });
      Rng start(11), rng(12);
      run_episode(map, setup, checked, start, rng);
      EXPECT_GT(checked.decisions, 10);
      EXPECT_GE(values.size(), 2u) << layout_type_name(t) << " " << nnql_ground_name(g);
      // Training stored each state in the engine of its value: every item of engine
      // a + 24 v was met with value v (the engines partition the memory).
      std::size_t items = 0;
      for (int e = 0; e < nnql.memory().actions(); ++e) items += nnql.memory().action(e).size();
      EXPECT_EQ(items, nnql.memory().items());
      EXPECT_EQ(nnql.memory().actions(), 24 * ground_values(g));
    }
  }
}

// ground_distances() along both headings by brute force, over whole episodes of every
// layout, and every feature is its own function of them (the Python Env's `ground`).
TEST(GroundFeature, DistancesAreTheFeaturesInputs) {
  for (LayoutType t : kGeneratedLayouts) {
    const PoleMap map = prototype_map(t, 9);
    const EpisodeSetup setup = episode_setup(25, IcsMode::AxisOrigin);
    NnqlPlanner nnql("lmd_code", ground_def(NnqlGround::None), StateKind::Code, 24, nullptr);
    nnql.set_training(true, 0);
    int finite = 0, apart = 0;
    Checked checked(nnql, [&](const PlanContext& ctx, int) {
      const Perception& p = *ctx.perception;
      const LocalMap& lm = p.local_map();
      const GroundDistances d = ground_distances(p);
      const auto along = [&](double theta, double sign) {
        return brute_unknown_along(lm, kGroundCell, p.robot().p, Vec2{std::cos(theta), std::sin(theta)} * sign,
                                   kGroundSearch);
      };
      EXPECT_EQ(d.ahead, along(p.robot().theta, 1));
      EXPECT_EQ(d.behind, along(p.robot().theta, -1));
      EXPECT_EQ(d.axis_ahead, along(p.frame().theta, 1));
      EXPECT_EQ(d.axis_behind, along(p.frame().theta, -1));
      finite += std::isfinite(d.ahead) ? 1 : 0;
      apart += d.ahead != d.axis_ahead ? 1 : 0;
      for (NnqlGround g : {NnqlGround::Ahead, NnqlGround::AheadBehind, NnqlGround::Axis}) {
        const NnqlDef def = ground_def(g);
        const double a = g == NnqlGround::Axis ? d.axis_ahead : d.ahead;
        const double b = g == NnqlGround::Axis ? d.axis_behind : d.behind;
        const auto bin = [](double x) { return x <= 20 ? 0 : x <= 60 ? 1 : 2; };
        const int want = g == NnqlGround::AheadBehind ? 3 * bin(a) + bin(b) : a <= 20 ? 0 : a <= b ? 1 : 2;
        EXPECT_EQ(ground_feature(def, p), want) << nnql_ground_name(g);
      }
    });
    Rng start(11), rng(12);
    run_episode(map, setup, checked, start, rng);
    EXPECT_GT(finite, 5) << layout_type_name(t);
    EXPECT_GT(apart, 0) << layout_type_name(t) << ": the heading and the frame's axis never differed";
  }
}

// Q(s, a) averages only the items stored with s's value.
TEST(GroundFeature, ValuesSplitTheMemory) {
  NnqlPlanner p("lmd_code", ground_def(NnqlGround::Ahead), StateKind::Code, 2, nullptr);
  ASSERT_EQ(p.memory().actions(), 6);
  NnqlState s = p.state_of(0x1234);
  s.ground = 2;
  p.memory().action(p.engine(1, s)).insert(s, 5.0);
  EXPECT_EQ(p.engine(1, s), 1 + 2 * 2);
  EXPECT_EQ(p.q_value(s, 1), 5.0);
  EXPECT_EQ(p.neighbour_count(s, 1), 1);
  NnqlState other = s;
  for (int v : {0, 1}) {
    other.ground = v;
    EXPECT_EQ(p.q_value(other, 1), 0.0);  // q0: nothing stored with this value
    EXPECT_EQ(p.neighbour_count(other, 1), 0);
  }
  // A context without perception cannot give the feature.
  PlanContext ctx;
  EXPECT_THROW(p.state_of(ctx), std::logic_error);
}

// A ground model is written as format version 2 and reads back the same; a model
// without one is still version 1; the expectation's ground feature must match.
TEST(GroundFeature, ModelsKeepTheFeature) {
  for (NnqlGround g : {NnqlGround::None, NnqlGround::Ahead, NnqlGround::AheadBehind, NnqlGround::Axis}) {
    NnqlModel m;
    m.method = "lmd_code";
    m.ics = IcsMode::AxisOrigin;
    m.planner = std::make_unique<NnqlPlanner>(m.method, ground_def(g, 25), StateKind::Code, 3, nullptr);
    Rng rng(5);
    for (int e = 0; e < m.planner->memory().actions(); ++e)
      for (int i = 0; i < 4; ++i) m.planner->memory().action(e).insert(m.planner->state_of(rng.next_u64()), e + i);
    const std::string bytes = serialize_model(m, 7);
    EXPECT_EQ(static_cast<int>(bytes[8]), g == NnqlGround::None ? 1 : 2);
    ModelExpectation expect;
    expect.method = "lmd_code";
    expect.kind = StateKind::Code;
    expect.actions = 3;
    expect.nnql = ground_def(g, 25);
    expect.max_items = 1000;
    const NnqlModel back = deserialize_model(bytes, "g.ammmodel", 7, &expect);
    EXPECT_EQ(back.planner->def().ground, g);
    EXPECT_EQ(back.planner->actions(), 3);
    EXPECT_EQ(serialize_model(back, 7), bytes);
    EXPECT_LE(bytes.size(), max_model_bytes(expect));
    // Another feature (or range) than the scenario's is refused.
    ModelExpectation other = expect;
    other.nnql = ground_def(g == NnqlGround::None ? NnqlGround::Ahead : NnqlGround::None, 25);
    EXPECT_THROW(deserialize_model(bytes, "g.ammmodel", 7, &other), ModelError);
    if (g != NnqlGround::None) {
      other.nnql = ground_def(g, 30);
      EXPECT_THROW(deserialize_model(bytes, "g.ammmodel", 7, &other), ModelError);
    }
  }
}

// A model file is data from outside: a ground block or memory count that a writer would
// never produce, under a valid checksum, is a ModelError naming what is wrong.
TEST(GroundFeature, ADamagedGroundBlockIsRefused) {
  NnqlModel m;
  m.method = "lmd_code";  // 8 bytes: the ground block starts at byte 101
  m.planner = std::make_unique<NnqlPlanner>(m.method, ground_def(NnqlGround::Ahead), StateKind::Code, 2, nullptr);
  const std::string good = serialize_model(m, 7);
  const auto reseal = [](std::string bytes) {
    const std::uint64_t sum = envelope_computed_checksum(bytes);
    for (int i = 0; i < 8; ++i)
      bytes[bytes.size() - 8 + static_cast<std::size_t>(i)] = static_cast<char>(sum >> (8 * i));
    return bytes;
  };
  const auto put_u32 = [](std::string& bytes, std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes[at + static_cast<std::size_t>(i)] = static_cast<char>(v >> (8 * i));
  };
  const auto message = [&](const std::string& bytes) {
    try {
      deserialize_model(bytes, "g.ammmodel", 7);
    } catch (const ModelError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  ASSERT_EQ(message(reseal(good)), "no error");
  std::string feature = good;
  put_u32(feature, 101, 7);
  EXPECT_NE(message(reseal(feature)).find("unknown ground feature 7"), std::string::npos);
  std::string range = good;
  range[105 + 7] = 0;  // the f64's high byte: 20 m becomes a tiny positive number
  range[105 + 6] = 0;
  EXPECT_NE(message(reseal(range)).find("ground range"), std::string::npos);
  std::string engines = good;
  put_u32(engines, 125, 5);  // not a multiple of the feature's 3 values
  EXPECT_NE(message(reseal(engines)).find("bad memory count 5"), std::string::npos);
}
