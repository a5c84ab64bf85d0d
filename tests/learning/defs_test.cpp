// Every agent Def refuses bad values where it is consumed, with a clear InputError,
// also when it is built in code rather than read by the scenario loader.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/error.h"
#include "episode/action_set.h"
#include "episode/episode.h"
#include "episode/episode_runner.h"
#include "learning/nnql.h"
#include "perception/descriptor.h"
#include "perception/local_map.h"
#include "perception/perception.h"
#include "sim/layout.h"
#include "support/errors.h"

namespace amm {
namespace {

using test::error_of_type;

TEST(AgentDefs, NnqlRefusesAZeroEpsilonDivisorAndBadRates) {
  auto planner = [](auto edit) {
    NnqlDef def;
    edit(def);
    try {
      NnqlPlanner p("t", def, StateKind::Code, 2, nullptr);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(planner([](NnqlDef&) {}), "");
  EXPECT_NE(planner([](NnqlDef& d) { d.epsilon_offset = 0; }).find("nnql.epsilon_offset"), std::string::npos);
  EXPECT_NE(planner([](NnqlDef& d) { d.alpha = 1.5; }).find("nnql.alpha must be in [0, 1]"), std::string::npos);
  EXPECT_NE(planner([](NnqlDef& d) { d.gamma = std::nan(""); }).find("nnql.gamma"), std::string::npos);
  EXPECT_NE(planner([](NnqlDef& d) { d.epochs = 0; }).find("nnql.epochs"), std::string::npos);
}

TEST(AgentDefs, DescriptorRefusesAFoldBeyondItsBits) {
  auto encoder = [](auto edit) { return test::refused<DescriptorEncoder, DescriptorDef>(edit); };
  // The encoder folds into 32 bits per map.
  EXPECT_EQ(encoder([](DescriptorDef& d) { d.fold = 33; }), "descriptor.fold must be in [1, 32], got 33");
  EXPECT_EQ(encoder([](DescriptorDef& d) { d.fold = 0; }), "descriptor.fold must be in [1, 32], got 0");
  EXPECT_EQ(encoder([](DescriptorDef& d) { d.grid = 0; }), "descriptor.grid must be in [1, 1024], got 0");
  EXPECT_EQ(encoder([](DescriptorDef& d) { d.cell = std::nan(""); }),
            "descriptor.cell must be positive and finite, got nan");
  EXPECT_EQ(encoder([](DescriptorDef& d) { d.fold = 32; }), "(no error)");
}

TEST(AgentDefs, LocalMapChecksItsDef) {
  auto local_map = [](auto edit) { return test::refused<LocalMap, LocalMapDef>(edit); };
  EXPECT_EQ(local_map([](LocalMapDef& d) { d.merge_radius = 0; }),
            "local_map.merge_radius must be positive and finite, got 0");
  EXPECT_EQ(local_map([](LocalMapDef& d) { d.free_resolution = std::nan(""); }),
            "local_map.free_resolution must be positive and finite, got nan");
  EXPECT_EQ(local_map([](LocalMapDef&) {}), "(no error)");
}

TEST(AgentDefs, PerceptionChecksEachPart) {
  auto perception = [](auto edit) { return test::refused<Perception, PerceptionDef>(edit); };
  EXPECT_EQ(perception([](PerceptionDef& p) { p.ics.bin_phases = 17; }), "ics.bin_phases must be in [1, 16], got 17");
  EXPECT_EQ(perception([](PerceptionDef& p) { p.ics.axis_step_deg = 0; }),
            "ics.axis_step_deg must be in (0, 180], got 0");
  EXPECT_EQ(perception([](PerceptionDef& p) { p.local_map.free_resolution = -1; }),
            "local_map.free_resolution must be positive and finite, got -1");
  EXPECT_EQ(perception([](PerceptionDef& p) { p.descriptor.fold = 40; }), "descriptor.fold must be in [1, 32], got 40");
  EXPECT_EQ(error_of_type([] { Perception x(PerceptionDef{}); }), "(no error)");
}

TEST(AgentDefs, ActionSetNeedsATranslationAndARotation) {
  auto actions = [](auto edit) { return test::refused<ActionSet, ActionSetDef>(edit); };
  EXPECT_EQ(actions([](ActionSetDef& a) { a.translation_steps.clear(); }),
            "actions.translation_steps must not be empty");
  EXPECT_EQ(actions([](ActionSetDef& a) { a.rotations_deg.clear(); }), "actions.rotations_deg must not be empty");
  EXPECT_EQ(actions([](ActionSetDef& a) {
              a.translation_steps = {10, -5};
            }),
            "actions.translation_steps must be positive and finite, got -5");
}

TEST(AgentDefs, EpisodeSetupDerivesItsCopiesOnce) {
  RobotDef robot;
  robot.orf.max_range = 12.5;
  PerceptionDef perception;
  perception.ics.range = 99;  // ignored: derived
  const EpisodeSetup s = make_episode_setup(0.2, robot, {}, {}, perception, IcsMode::Axis);
  EXPECT_EQ(s.pole_radius, 0.2);
  EXPECT_EQ(s.perception.local_map.pole_radius, 0.2);
  EXPECT_EQ(s.perception.ics.range, 12.5);
  EXPECT_EQ(s.perception.ics.mode, IcsMode::Axis);
  EXPECT_EQ(s.world().pole_radius, 0.2);
  EXPECT_EQ(s.world().robot_radius, robot.radius);
  EXPECT_NO_THROW(s.validate());
}

TEST(AgentDefs, AnEpisodeRefusesASetupWhoseCopiesDisagree) {
  LayoutDef d;
  Rng rng(1);
  const PoleMap map = make_prototype(d, rng);
  EpisodeSetup s;
  s.pole_radius = 0.2;  // by hand, without the local map's copy
  EXPECT_EQ(error_of_type([&] { Episode e(map, s, rng); }),
            "perception.local_map.pole_radius must equal the setup's pole_radius (use make_episode_setup)");
  s = EpisodeSetup{};
  s.robot.orf.max_range = 20;
  EXPECT_EQ(error_of_type([&] { Episode e(map, s, rng); }),
            "perception.ics.range must equal robot.orf.max_range (use make_episode_setup)");
  s = make_episode_setup(0.1, RobotDef{}, {}, {}, {}, IcsMode::None);
  s.episode.start_attempts = 0;
  EXPECT_EQ(error_of_type([&] { Episode e(map, s, rng); }),
            "episode.start_attempts must be at least 1 and finite, got 0");
  s = make_episode_setup(0.1, RobotDef{}, {}, {}, {}, IcsMode::None);
  s.robot.radius = 0;
  EXPECT_EQ(error_of_type([&] { Episode e(map, s, rng); }), "world.robot_radius must be positive and finite, got 0");
}

}  // namespace
}  // namespace amm
