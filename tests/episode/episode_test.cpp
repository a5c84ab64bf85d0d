#include "episode/episode.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "episode/action_set.h"
#include "episode/episode_runner.h"
#include "episode/planner.h"
#include "sim/environment.h"
#include "sim/layout.h"
#include "tests/support/episodes.h"
#include "tests/support/scenes.h"

using namespace amm;
using namespace amm::test;

TEST(ActionSet, TwentyFourDistinctTranslations) {
  const ActionSet actions(ActionSetDef{});
  ASSERT_EQ(actions.size(), 24);
  std::set<std::pair<double, double>> seen;
  for (const Action& a : actions.all()) {
    EXPECT_GT(std::fabs(a.translation.x) + std::fabs(a.translation.y), 0);
    for (double v : {a.translation.x, a.translation.y}) {
      EXPECT_TRUE(v == 0 || v == 10 || v == -10 || v == 20 || v == -20) << v;
    }
    seen.insert({a.translation.x, a.translation.y});
  }
  EXPECT_EQ(seen.size(), 24u);
  EXPECT_NEAR(actions.reach(), std::hypot(20, 20), 1e-12);
  ActionSetDef with_rotations;
  with_rotations.rotations_deg = {0, 90};
  EXPECT_EQ(ActionSet(with_rotations).size(), 48);
}

TEST(ActionSet, DestinationFacesTheMoveInTheGivenFrame) {
  const ActionSet actions(ActionSetDef{});
  int forward = -1;
  for (int a = 0; a < actions.size(); ++a) {
    if (actions[a].translation == Vec2{10, 0}) forward = a;
  }
  ASSERT_GE(forward, 0);
  const Pose2 from{{5, 5}, 0.2};
  const Pose2 frame{{0, 0}, M_PI / 2};
  const Pose2 d = actions.destination(from, frame, forward);
  EXPECT_NEAR(d.p.x, 5, 1e-9);
  EXPECT_NEAR(d.p.y, 15, 1e-9);
  EXPECT_NEAR(d.theta, M_PI / 2, 1e-12);
}

namespace {

// Records every scan and checks each chosen action against the rule, by brute force.
class RuleChecker final : public EpisodeObserver {
 public:
  RuleChecker(const PoleMap& map, const EpisodeSetup& setup) : map_(map), setup_(setup), actions_(setup.actions) {
    detected_.assign(map.size(), 0);
  }
  void on_step(int t, const World&, const Scan& scan, const Perception& perception, const EpisodeStep& step) override {
    if (t > 0) {
      // Recompute the executable actions at the previous pose with the detections so far.
      int count = 0;
      bool chosen_ok = step.action < 0;
      for (int a = 0; a < actions_.size(); ++a) {
        const Pose2 dest = actions_.destination(prev_, prev_frame_, a);
        bool free = true, sees = false;
        for (std::size_t i = 0; i < map_.size(); ++i) {
          const double d = (map_.poles[i].pos() - dest.p).norm();
          if (d <= setup_.robot.radius + setup_.pole_radius) free = false;
          if (detected_[i] && d <= setup_.robot.orf.max_range) sees = true;
        }
        const bool ok = free && sees;
        count += ok;
        if (a == step.action) chosen_ok = ok;
      }
      EXPECT_EQ(count, step.executable) << "step " << t;
      EXPECT_TRUE(chosen_ok) << "step " << t;
      if (count == 0) {
        EXPECT_EQ(step.pose, prev_);
      }
    }
    int fresh = 0;
    for (std::int32_t id : scan.pole) {
      if (id >= 0 && !detected_[id]) {
        detected_[id] = 1;
        ++fresh;
      }
    }
    EXPECT_EQ(fresh, step.reward);
    prev_ = step.pose;
    // The action frame: the perception's frame placed through the true pose.
    prev_frame_ = {step.pose.p, step.pose.theta + perception.frame().theta - step.odometry.theta};
    ++steps_;
  }
  int steps_ = 0;

 private:
  const PoleMap& map_;
  EpisodeSetup setup_;
  ActionSet actions_;
  std::vector<std::uint8_t> detected_;
  Pose2 prev_, prev_frame_;
};

}  // namespace

TEST(Episode, RandomPolicyFollowsTheRules) {
  for (auto& [t, mode, map, setup] : layout_cases(3, 40)) {
    RandomPlanner planner;
    RuleChecker checker(map, setup);
    Rng start(1), rng(2);
    const EpisodeTrace trace = run_episode(map, setup, planner, start, rng, &checker);
    ASSERT_EQ(trace.steps.size(), 41u);
    EXPECT_EQ(checker.steps_, 41);
    EXPECT_GT(trace.steps[0].detected, 0) << "the start pose sees a pole";
    int total = 0;
    for (std::size_t i = 0; i < trace.steps.size(); ++i) {
      total += trace.steps[i].reward;
      if (i) {
        EXPECT_GE(trace.steps[i].detected, trace.steps[i - 1].detected);
      }
    }
    EXPECT_EQ(total, trace.steps.back().detected);
    EXPECT_GT(trace.steps.back().detected, trace.steps[0].detected) << layout_type_name(t);
    // With zero odometry noise the estimate is the true pose in the start frame.
    const Pose2 origin = trace.steps[0].pose;
    for (const EpisodeStep& s : trace.steps) {
      const Vec2 expect = origin.inverse_apply(s.pose.p);
      EXPECT_NEAR(s.odometry.p.x, expect.x, 1e-6);
      EXPECT_NEAR(s.odometry.p.y, expect.y, 1e-6);
    }
  }
}

TEST(Episode, SameStreamsSameTrace) {
  const PoleMap map = prototype_map(LayoutType::Road, 4);
  EpisodeSetup setup;
  setup.robot.orf.range_noise = 0.02;
  setup.robot.orf.dropout = 0.05;
  setup.robot.odometry.translation_noise = 0.01;
  setup.perception.local_map.odometry = setup.robot.odometry;  // what make_episode_setup() derives
  RandomPlanner planner;
  auto run = [&](std::uint64_t a, std::uint64_t b) {
    Rng start(a), rng(b);
    return run_episode(map, setup, planner, start, rng);
  };
  const EpisodeTrace x = run(5, 6), y = run(5, 6), z = run(5, 7);
  ASSERT_EQ(x.steps.size(), y.steps.size());
  bool differs = false;
  for (std::size_t i = 0; i < x.steps.size(); ++i) {
    EXPECT_EQ(x.steps[i].pose, y.steps[i].pose);
    EXPECT_EQ(x.steps[i].odometry, y.steps[i].odometry);
    EXPECT_EQ(x.steps[i].action, y.steps[i].action);
    differs |= !(x.steps[i].pose == z.steps[i].pose);
  }
  EXPECT_EQ(x.steps[0].pose, z.steps[0].pose) << "the start pose depends on the start stream only";
  EXPECT_TRUE(differs);
}

TEST(Episode, StartPoseSeesAPoleAndNoPoleIsAnError) {
  const PoleMap map = prototype_map(LayoutType::Circular, 5);
  World world(map, WorldDef{});
  const RangeFinder orf(RangeFinderDef{});
  Rng rng(9);
  Scan scan;
  for (int i = 0; i < 100; ++i) {
    const Pose2 p = sample_start_pose(world, orf, EpisodeDef{}, rng);
    EXPECT_TRUE(world.is_free(p.p));
    orf.cast(world, p, scan);
    bool hit = false;
    for (int k = 0; k < scan.rays(); ++k) hit |= scan.hit(k);
    EXPECT_TRUE(hit);
  }
  const PoleMap empty;
  World none(empty, WorldDef{});
  EXPECT_THROW(sample_start_pose(none, orf, EpisodeDef{}, rng), EpisodeError);
}

// episode.start_min_poles: every start scan hits that many distinct poles, and a map
// where no pose can (one pole) is a clear error naming the key.
TEST(Episode, StartPoseSeesTheRequiredNumberOfPoles) {
  const PoleMap map = prototype_map(LayoutType::Circular, 5);
  World world(map, WorldDef{});
  const RangeFinder orf(RangeFinderDef{});
  EpisodeDef def;
  def.start_min_poles = 4;
  Rng rng(10);
  Scan scan;
  for (int i = 0; i < 50; ++i) {
    const Pose2 p = sample_start_pose(world, orf, def, rng);
    orf.cast(world, p, scan);
    std::vector<std::int32_t> ids;
    for (int k = 0; k < scan.rays(); ++k) {
      if (scan.hit(k)) ids.push_back(scan.pole[static_cast<std::size_t>(k)]);
    }
    std::sort(ids.begin(), ids.end());
    EXPECT_GE(std::unique(ids.begin(), ids.end()) - ids.begin(), 4);
  }
  PoleMap lone;
  lone.poles = {{0, 0}};
  World one(lone, WorldDef{});
  def.start_min_poles = 2;
  def.start_attempts = 50;
  try {
    sample_start_pose(one, orf, def, rng);
    FAIL() << "expected an EpisodeError";
  } catch (const EpisodeError& e) {
    EXPECT_NE(
        std::string(e.what()).find("sees 2 poles in 50 attempts (episode.start_attempts, episode.start_min_poles)"),
        std::string::npos)
        << e.what();
  }
}

namespace {
class BadPlanner final : public Planner {
 public:
  std::string name() const override { return "bad"; }
  int choose(const PlanContext& ctx, Rng&) override {
    for (std::size_t a = 0; a < ctx.executable->size(); ++a) {
      if (!(*ctx.executable)[a]) return static_cast<int>(a);
    }
    return 99;
  }
};
}  // namespace

TEST(Episode, NonExecutableChoiceIsAnError) {
  const PoleMap map = prototype_map(LayoutType::Circular, 6);
  EpisodeSetup setup;
  BadPlanner planner;
  Rng start(1), rng(2);
  EXPECT_THROW(run_episode(map, setup, planner, start, rng), EpisodeError);
}

namespace {
// The LMD code and local map size after every step.
class CodeRecorder final : public EpisodeObserver {
 public:
  void on_step(int, const World&, const Scan& scan, const Perception& perception, const EpisodeStep&) override {
    codes.push_back(perception.code());
    landmarks.push_back(perception.local_map().landmarks().size());
    ranges.push_back(scan.range);
  }
  std::vector<std::uint64_t> codes;
  std::vector<std::size_t> landmarks;
  std::vector<std::vector<float>> ranges;
};
}  // namespace

TEST(Episode, SteppingByHandEqualsRunEpisode) {
  for (auto& [t, mode, map, setup] : layout_cases(7, 30)) {
    setup.robot.orf.range_noise = 0.02;
    setup.robot.orf.dropout = 0.05;
    setup.robot.odometry.translation_noise = 0.01;
    setup.robot.odometry.rotation_noise_deg = 0.5;
    setup.perception.local_map.odometry = setup.robot.odometry;  // what make_episode_setup() derives
    RandomPlanner planner;
    CodeRecorder recorded;
    Rng start_a(11), rng_a(12);
    const EpisodeTrace a = run_episode(map, setup, planner, start_a, rng_a, &recorded);

    Rng start_b(11), rng_b(12);
    Episode e(map, setup, rng_b);
    e.reset(start_b);
    std::vector<std::uint64_t> codes{e.perception().code()};
    std::vector<std::vector<float>> ranges{e.scan().range};
    for (int step = 1; step <= setup.episode.steps; ++step) {
      const PlanContext& ctx = e.context();
      EXPECT_EQ(ctx.step, step);
      const int chosen = ctx.executable_count > 0 ? planner.choose(ctx, rng_b) : -1;
      const EpisodeStep& s = e.step(chosen);
      EXPECT_EQ(s.action, chosen);
      codes.push_back(e.perception().code());
      ranges.push_back(e.scan().range);
    }
    const EpisodeTrace& b = e.trace();
    ASSERT_EQ(a.steps.size(), b.steps.size());
    EXPECT_EQ(a.pole_count, b.pole_count);
    for (std::size_t i = 0; i < a.steps.size(); ++i) {
      EXPECT_EQ(a.steps[i].pose, b.steps[i].pose) << i;
      EXPECT_EQ(a.steps[i].odometry, b.steps[i].odometry) << i;
      EXPECT_EQ(a.steps[i].action, b.steps[i].action) << i;
      EXPECT_EQ(a.steps[i].reward, b.steps[i].reward) << i;
      EXPECT_EQ(a.steps[i].detected, b.steps[i].detected) << i;
      EXPECT_EQ(a.steps[i].executable, b.steps[i].executable) << i;
    }
    EXPECT_EQ(recorded.codes, codes);
    EXPECT_EQ(recorded.ranges, ranges);
    EXPECT_EQ(rng_a.next_u64(), rng_b.next_u64()) << "the same numbers were drawn";
  }
}

TEST(Episode, SteppingChecksTheAction) {
  const PoleMap map = prototype_map(LayoutType::Circular, 6);
  EpisodeSetup setup;
  Rng start(1), rng(2);
  Episode e(map, setup, rng);
  EXPECT_THROW(e.step(0), EpisodeError) << "before reset";
  e.reset(start);
  const PlanContext& ctx = e.context();
  ASSERT_GT(ctx.executable_count, 0);
  int bad = -1, good = -1;
  for (int a = 0; a < e.actions().size(); ++a) ((*ctx.executable)[static_cast<std::size_t>(a)] ? good : bad) = a;
  EXPECT_THROW(e.step(-1), EpisodeError) << "staying while an action is executable";
  EXPECT_THROW(e.step(e.actions().size()), EpisodeError);
  if (bad >= 0) {
    EXPECT_THROW(e.step(bad), EpisodeError);
  }
  EXPECT_EQ(e.t(), 0);
  const Pose2 dest = e.destinations()[static_cast<std::size_t>(good)];
  EXPECT_EQ(e.step(good).pose, dest);
  EXPECT_EQ(e.t(), 1);
}

TEST(RandomPlanner, UniformOverExecutable) {
  std::vector<std::uint8_t> exec{0, 1, 0, 1, 1, 0};
  RandomPlanner p;
  Rng rng(3);
  std::vector<int> counts(6, 0);
  for (int i = 0; i < 30000; ++i) counts[p.choose(PlanContext{1, &exec, 3}, rng)]++;
  EXPECT_EQ(counts[0] + counts[2] + counts[5], 0);
  for (int a : {1, 3, 4}) EXPECT_NEAR(counts[a], 10000, 400);
}
