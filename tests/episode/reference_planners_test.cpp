// The reference policies (episode/reference_planners.h): their rules checked by brute
// force, and their behaviour pinned on fixed seeds.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include "episode/action_set.h"
#include "episode/episode.h"
#include "episode/reference_planners.h"
#include "sim/layout.h"
#include "sim/range_finder.h"
#include "sim/world.h"
#include "tests/support/episodes.h"
#include "tests/support/scenes.h"

using namespace amm;
using namespace amm::test;

namespace {

int action_of(const ActionSet& actions, Vec2 t) {
  for (int a = 0; a < actions.size(); ++a)
    if (actions[a].translation == t) return a;
  return -1;
}

// Wraps a planner and checks each of its choices against a rule.
class Checked final : public Planner {
 public:
  using Rule = std::function<void(const PlanContext&, int)>;
  Checked(Planner& inner, Rule rule) : inner_(inner), rule_(std::move(rule)) {}
  std::string name() const override { return inner_.name(); }
  int choose(const PlanContext& ctx, Rng& rng) override {
    const int a = inner_.choose(ctx, rng);
    rule_(ctx, a);
    ++decisions;
    return a;
  }
  int decisions = 0;

 private:
  Planner& inner_;
  Rule rule_;
};

}  // namespace

TEST(ForwardPlanner, TakesPlusTwentyAlongXOrTheClosestExecutable) {
  const ActionSet actions(ActionSetDef{});
  std::vector<std::uint8_t> exec(static_cast<std::size_t>(actions.size()), 1);
  PlanContext ctx;
  ctx.executable = &exec;
  ctx.executable_count = actions.size();
  ctx.actions = &actions;
  ForwardPlanner planner;
  Rng rng(1);
  EXPECT_EQ(planner.choose(ctx, rng), action_of(actions, {20, 0}));
  // Without (20, 0): (10, 0), (20, -10) and (20, 10) are all 10 m from it; the
  // smallest index wins, and actions are listed x ascending, so (10, 0).
  exec[static_cast<std::size_t>(action_of(actions, {20, 0}))] = 0;
  EXPECT_EQ(planner.choose(ctx, rng), action_of(actions, {10, 0}));
  exec[static_cast<std::size_t>(action_of(actions, {10, 0}))] = 0;
  EXPECT_EQ(planner.choose(ctx, rng), action_of(actions, {20, -10}));
  // Only backwards moves left: the one closest to (20, 0) is (0, -10) or (0, 10)
  // (distance sqrt(500)) before (-10, 0) (distance 30).
  std::fill(exec.begin(), exec.end(), 0);
  exec[static_cast<std::size_t>(action_of(actions, {-10, 0}))] = 1;
  exec[static_cast<std::size_t>(action_of(actions, {0, 10}))] = 1;
  EXPECT_EQ(planner.choose(ctx, rng), action_of(actions, {0, 10}));
  // It never draws from the Rng.
  Rng a(5), b(5);
  planner.choose(ctx, a);
  EXPECT_EQ(a.next_u64(), b.next_u64());
}

TEST(GreedyOraclePlanner, ChoosesAnActionWithTheMostNewPolesByBruteForce) {
  for (LayoutType t : kGeneratedLayouts) {
    const PoleMap map = prototype_map(t, 11);
    EpisodeSetup setup = episode_setup(25, IcsMode::AxisOrigin);
    GreedyOraclePlanner oracle;
    const RangeFinder reference(setup.robot.orf);
    Checked checked(oracle, [&](const PlanContext& ctx, int chosen) {
      // The one-ray-at-a-time cast (Box2D's own ray cast) is the reference here.
      std::vector<int> fresh(ctx.executable->size(), -1);
      Scan scan;
      for (std::size_t a = 0; a < fresh.size(); ++a) {
        if (!(*ctx.executable)[a]) continue;
        reference.cast_per_ray(*ctx.world, (*ctx.destinations)[a], scan);
        std::vector<int> ids;
        for (const std::int32_t id : scan.pole)
          if (id >= 0 && !(*ctx.detected)[static_cast<std::size_t>(id)]) ids.push_back(id);
        std::sort(ids.begin(), ids.end());
        fresh[a] = static_cast<int>(std::unique(ids.begin(), ids.end()) - ids.begin());
      }
      const int best = *std::max_element(fresh.begin(), fresh.end());
      ASSERT_GE(chosen, 0);
      EXPECT_EQ(fresh[static_cast<std::size_t>(chosen)], best) << layout_type_name(t) << " step " << ctx.step;
    });
    Rng start(3), rng(4);
    const EpisodeTrace trace = run_episode(map, setup, checked, start, rng);
    EXPECT_GT(checked.decisions, 10);
    EXPECT_GT(trace.steps.back().detected, trace.steps.front().detected);
  }
}

// Fixed seeds: a change to the policies, the action frame or the episode rules shows
// here. Update the numbers only for a deliberate change, and say so in the commit.
TEST(ReferencePolicies, PinnedDetectionsOnFixedSeeds) {
  std::vector<int> got;
  for (LayoutType t : kGeneratedLayouts) {
    const PoleMap map = prototype_map(t, 21);
    EpisodeSetup setup = episode_setup(50, IcsMode::AxisOrigin);
    ForwardPlanner forward;
    GreedyOraclePlanner oracle;
    for (Planner* p : std::initializer_list<Planner*>{&forward, &oracle}) {
      Rng start(7), rng(8);
      got.push_back(run_episode(map, setup, *p, start, rng).steps.back().detected);
    }
  }
  const std::vector<int> pinned{99, 100, 1032, 616, 987, 1080};
  EXPECT_EQ(got, pinned);
}
