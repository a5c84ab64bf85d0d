// The reference policies (episode/reference_planners.h): their rules checked by brute
// force, and their behaviour pinned on fixed seeds.
#include "episode/reference_planners.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>

#include "episode/action_set.h"
#include "episode/episode.h"
#include "episode/episode_record.h"
#include "episode/executability.h"
#include "perception/perception.h"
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

namespace {
// One fresh planner of each type.
template <class... P>
std::vector<std::unique_ptr<Planner>> fresh_planners() {
  std::vector<std::unique_ptr<Planner>> v;
  (v.push_back(std::make_unique<P>()), ...);
  return v;
}

// Poles detected after 50 steps on each generated layout (prototype seed 21, start
// stream 7, episode stream 8) by each of the planners `make` returns (fresh per layout).
std::vector<int> detections_on_fixed_seeds(const std::function<std::vector<std::unique_ptr<Planner>>()>& make) {
  std::vector<int> got;
  for (LayoutType t : kGeneratedLayouts) {
    const PoleMap map = prototype_map(t, 21);
    const EpisodeSetup setup = episode_setup(50, IcsMode::AxisOrigin);
    for (const auto& p : make()) {
      Rng start(7), rng(8);
      got.push_back(run_episode(map, setup, *p, start, rng).steps.back().detected);
    }
  }
  return got;
}
}  // namespace

// Fixed seeds: a change to the policies, the action frame or the episode rules shows
// here. Update the numbers only for a deliberate change, and say so in the commit.
TEST(ReferencePolicies, PinnedDetectionsOnFixedSeeds) {
  const std::vector<int> got = detections_on_fixed_seeds(fresh_planners<ForwardPlanner, GreedyOraclePlanner>);
  const std::vector<int> pinned{99, 100, 1032, 616, 987, 1080};
  EXPECT_EQ(got, pinned);
}

// ---------------------------------------------------------------------------------
// lookahead_oracle and frontier against brute force, and what they guarantee.

namespace {

// Brute force of the look-ahead: every sequence of `steps` moves from `pose`, each
// executable by the episode's rule given what the sequence detected, scans by the
// one-ray-at-a-time cast; no memo, no bound. Returns the most new poles.
int brute_lookahead(const World& world, const ActionSet& actions, const RangeFinder& orf, const Pose2& pose,
                    const Pose2& frame, std::vector<std::uint8_t>& detected, int steps) {
  if (steps == 0) return 0;
  std::vector<std::uint8_t> exec;
  std::vector<Pose2> dest;
  ExecutabilityScratch scratch;
  mark_executable(world, actions, orf.def().max_range, pose, frame, detected, exec, dest, scratch);
  int best = 0;
  Scan scan;
  for (std::size_t a = 0; a < exec.size(); ++a) {
    if (!exec[a]) continue;
    orf.cast_per_ray(world, dest[a], scan);
    std::vector<std::int32_t> fresh;
    for (const std::int32_t id : scan.pole) {
      if (id >= 0 && !detected[static_cast<std::size_t>(id)]) {
        detected[static_cast<std::size_t>(id)] = 1;
        fresh.push_back(id);
      }
    }
    best = std::max(best, static_cast<int>(fresh.size()) +
                              brute_lookahead(world, actions, orf, dest[a], frame, detected, steps - 1));
    for (const std::int32_t id : fresh) detected[static_cast<std::size_t>(id)] = 0;
  }
  return best;
}

int fresh_poles(const RangeFinder& orf, const World& world, const Pose2& at,
                const std::vector<std::uint8_t>& detected) {
  Scan scan;
  orf.cast_per_ray(world, at, scan);
  std::vector<int> ids;
  for (const std::int32_t id : scan.pole)
    if (id >= 0 && !detected[static_cast<std::size_t>(id)]) ids.push_back(id);
  std::sort(ids.begin(), ids.end());
  return static_cast<int>(std::unique(ids.begin(), ids.end()) - ids.begin());
}

// A smaller scene than the prototypes: the layout's poles within `radius` of its first.
PoleMap small_scene(LayoutType t, std::uint64_t seed, double radius) {
  const PoleMap full = prototype_map(t, seed);
  PoleMap out;
  const Vec2 c = full.poles.front().pos();
  for (const auto& p : full.poles)
    if ((p.pos() - c).norm() <= radius) out.poles.push_back(p);
  return out;
}

}  // namespace

TEST(LookaheadOraclePlanner, TotalsAndChoiceEqualBruteForceOnSmallScenes) {
  for (LayoutType t : kGeneratedLayouts) {
    for (const int horizon : {1, 2, 3}) {
      const PoleMap map = small_scene(t, 11, 60);
      const EpisodeSetup setup = episode_setup(horizon == 3 ? 4 : 12, IcsMode::AxisOrigin);
      LookaheadOraclePlanner oracle(horizon), probe(horizon);
      const RangeFinder reference(setup.robot.orf);
      Checked checked(oracle, [&](const PlanContext& ctx, int chosen) {
        std::vector<ActionScore> scores;
        ASSERT_TRUE(probe.explain(ctx, scores));
        std::vector<std::uint8_t> detected = *ctx.detected;
        int best = -1;
        for (const ActionScore& s : scores) {
          const Pose2& d = (*ctx.destinations)[static_cast<std::size_t>(s.action)];
          const int first = fresh_poles(reference, *ctx.world, d, detected);
          EXPECT_EQ(s.support, first);
          std::vector<std::uint8_t> after = detected;
          Scan scan;
          reference.cast_per_ray(*ctx.world, d, scan);
          for (const std::int32_t id : scan.pole)
            if (id >= 0) after[static_cast<std::size_t>(id)] = 1;
          const int total =
              first + brute_lookahead(*ctx.world, *ctx.actions, reference, d, ctx.frame, after, horizon - 1);
          EXPECT_EQ(s.value, total) << layout_type_name(t) << " horizon " << horizon << " step " << ctx.step;
          best = std::max(best, total);
        }
        ASSERT_GE(chosen, 0);
        // The choice: the best total, then the most new poles at once, then forward's rule.
        const auto it =
            std::find_if(scores.begin(), scores.end(), [&](const ActionScore& s) { return s.action == chosen; });
        ASSERT_NE(it, scores.end());
        EXPECT_EQ(it->value, best);
        std::vector<std::uint8_t> tied(ctx.executable->size(), 0);
        int most_first = -1;
        for (const ActionScore& s : scores)
          if (s.value == best) most_first = std::max(most_first, s.support);
        int count = 0;
        for (const ActionScore& s : scores) {
          if (s.value == best && s.support == most_first) {
            tied[static_cast<std::size_t>(s.action)] = 1;
            ++count;
          }
        }
        PlanContext among = ctx;
        among.executable = &tied;
        among.executable_count = count;
        Rng unused(1);
        EXPECT_EQ(chosen, ForwardPlanner().choose(among, unused));
      });
      Rng start(3), rng(4);
      run_episode(map, setup, checked, start, rng);
      EXPECT_GE(checked.decisions, 3) << layout_type_name(t);
    }
  }
}

TEST(LookaheadOraclePlanner, HorizonOneIsAGreedyChoiceAndNeverDrawsFromTheRng) {
  for (LayoutType t : kGeneratedLayouts) {
    const PoleMap map = prototype_map(t, 12);
    const EpisodeSetup setup = episode_setup(20, IcsMode::AxisOrigin);
    LookaheadOraclePlanner oracle(1);
    const RangeFinder reference(setup.robot.orf);
    Checked checked(oracle, [&](const PlanContext& ctx, int chosen) {
      int best = -1;
      for (std::size_t a = 0; a < ctx.executable->size(); ++a)
        if ((*ctx.executable)[a])
          best = std::max(best, fresh_poles(reference, *ctx.world, (*ctx.destinations)[a], *ctx.detected));
      EXPECT_EQ(
          fresh_poles(reference, *ctx.world, (*ctx.destinations)[static_cast<std::size_t>(chosen)], *ctx.detected),
          best);
    });
    Rng start(5), rng(6);
    run_episode(map, setup, checked, start, rng);
    // The planner never drew: the stream is where an episode of forward leaves it.
    ForwardPlanner forward;
    Rng start2(5), rng2(6);
    run_episode(map, setup, forward, start2, rng2);
    EXPECT_EQ(rng.next_u64(), rng2.next_u64());
  }
  EXPECT_THROW(LookaheadOraclePlanner(0), InputError);
  EXPECT_THROW(LookaheadOraclePlanner(ReferenceDef::kMaxHorizon + 1), InputError);
}

// The target on fixed seeds at small scale: over the same start poses, the
// look-ahead's mean detections after T steps are never below forward's or the one-step
// oracle's, on every layout.
TEST(LookaheadOraclePlanner, NotBelowForwardOrGreedyOnFixedSeeds) {
  for (LayoutType t : kGeneratedLayouts) {
    const PoleMap map = prototype_map(t, 31);
    const EpisodeSetup setup = episode_setup(40, IcsMode::AxisOrigin);
    double sum[3] = {0, 0, 0};
    for (std::uint64_t k = 0; k < 6; ++k) {
      ForwardPlanner forward;
      GreedyOraclePlanner greedy;
      LookaheadOraclePlanner lookahead;
      Planner* planners[3] = {&forward, &greedy, &lookahead};
      for (int i = 0; i < 3; ++i) {
        Rng start(100 + k), rng(200 + k);
        sum[i] += run_episode(map, setup, *planners[i], start, rng).steps.back().detected;
      }
    }
    EXPECT_GE(sum[2], sum[0]) << layout_type_name(t) << ": lookahead below forward";
    EXPECT_GE(sum[2], sum[1]) << layout_type_name(t) << ": lookahead below greedy_oracle";
  }
}

namespace {

// Brute force of the frontier rule (reference_planners.h), straight from its words:
// every cell of a box around the robot classified by plain FreeGrid::is_free and a loop
// over the landmarks, no memo.
int brute_frontier(const PlanContext& ctx, double cell, double search_radius) {
  const Perception& perception = *ctx.perception;
  const LocalMap& map = perception.local_map();
  const double range = perception.def().ics.range;
  const auto fl = [cell](double v) { return static_cast<std::int64_t>(std::floor(v / cell)); };
  const auto centre = [cell](std::int64_t x, std::int64_t y) {
    return Vec2{(static_cast<double>(x) + 0.5) * cell, (static_cast<double>(y) + 0.5) * cell};
  };
  const auto state = [&](std::int64_t x, std::int64_t y) {  // 1 unknown, 2 free, 3 landmark
    for (const Landmark& l : map.landmarks())
      if (fl(l.pos.x) == x && fl(l.pos.y) == y) return 3;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        if (map.free_space().is_free({(static_cast<double>(x) + (1 + 2 * a) / 6.0) * cell,
                                      (static_cast<double>(y) + (1 + 2 * b) / 6.0) * cell}))
          return 2;
    return 1;
  };
  const auto frontier = [&](std::int64_t x, std::int64_t y) {
    return state(x, y) == 2 &&
           (state(x + 1, y) == 1 || state(x - 1, y) == 1 || state(x, y + 1) == 1 || state(x, y - 1) == 1);
  };
  const Pose2& own = perception.robot();
  int best = -1;
  double best_score = 0;
  std::vector<Vec2> dest(ctx.executable->size());
  for (std::size_t a = 0; a < ctx.executable->size(); ++a) {
    if (!(*ctx.executable)[a]) continue;
    const Vec2 d = ctx.actions->destination(own, perception.frame(), static_cast<int>(a)).p;
    dest[a] = d;
    int unknown = 0;
    bool reaches = false;
    for (std::int64_t y = fl(d.y - range) - 1; y <= fl(d.y + range) + 1; ++y) {
      for (std::int64_t x = fl(d.x - range) - 1; x <= fl(d.x + range) + 1; ++x) {
        if ((centre(x, y) - d).norm2() > range * range) continue;
        unknown += state(x, y) == 1;
        reaches = reaches || frontier(x, y);
      }
    }
    const double score = unknown * cell * cell / (*ctx.actions)[static_cast<int>(a)].translation.norm();
    if (reaches && (best < 0 || score > best_score)) {
      best = static_cast<int>(a);
      best_score = score;
    }
  }
  if (best >= 0) return best;
  double nearest = 1e300;
  Vec2 target{};
  const std::int64_t r = static_cast<std::int64_t>(std::ceil(search_radius / cell));
  for (std::int64_t y = fl(own.p.y) - r; y <= fl(own.p.y) + r; ++y) {
    for (std::int64_t x = fl(own.p.x) - r; x <= fl(own.p.x) + r; ++x) {
      const double d = (centre(x, y) - own.p).norm();
      if (d < nearest && frontier(x, y)) {
        nearest = d;
        target = centre(x, y);
      }
    }
  }
  double best_d2 = 0;
  for (std::size_t a = 0; a < ctx.executable->size(); ++a) {
    if (!(*ctx.executable)[a]) continue;
    const double d2 = nearest < 1e300 ? (dest[a] - target).norm2() : 0.0;
    if (best < 0 || d2 < best_d2) {
      best = static_cast<int>(a);
      best_d2 = d2;
    }
  }
  return best;
}

}  // namespace

TEST(FrontierPlanner, EqualsBruteForceAndReadsNoGroundTruth) {
  for (LayoutType t : kGeneratedLayouts) {
    const PoleMap map = small_scene(t, 13, 80);
    const EpisodeSetup setup = episode_setup(25, IcsMode::AxisOrigin);
    FrontierPlanner frontier(1.0, 40.0), blind(1.0, 40.0);
    Checked checked(frontier, [&](const PlanContext& ctx, int chosen) {
      EXPECT_EQ(chosen, brute_frontier(ctx, 1.0, 40.0)) << layout_type_name(t) << " step " << ctx.step;
      // The same choice from a context without the ground-truth fields.
      PlanContext own = ctx;
      own.world = nullptr;
      own.orf = nullptr;
      own.destinations = nullptr;
      own.detected = nullptr;
      own.pose = Pose2{};
      own.frame = Pose2{};
      Rng unused(1);
      EXPECT_EQ(blind.choose(own, unused), chosen);
    });
    Rng start(3), rng(4);
    const EpisodeTrace trace = run_episode(map, setup, checked, start, rng);
    EXPECT_GT(checked.decisions, 10);
    EXPECT_GT(trace.steps.back().detected, trace.steps.front().detected);
  }
}

// Asking explain() before every choose() (what amm render --trace does) leaves every
// reference policy's episode as it was.
TEST(ReferencePolicies, ExplainChangesNoChoice) {
  const PoleMap map = prototype_map(LayoutType::Rectangular, 21);
  const EpisodeSetup setup = episode_setup(30, IcsMode::AxisOrigin);
  const auto planners = fresh_planners<ForwardPlanner, GreedyOraclePlanner, FrontierPlanner, LookaheadOraclePlanner>;
  auto plain = planners(), explained = planners();
  for (std::size_t i = 0; i < plain.size(); ++i) {
    ExplainingPlanner e(*explained[i]);
    Rng s1(7), r1(8), s2(7), r2(8);
    const EpisodeTrace a = run_episode(map, setup, *plain[i], s1, r1);
    const EpisodeTrace b = run_episode(map, setup, e, s2, r2);
    ASSERT_EQ(a.steps.size(), b.steps.size());
    for (std::size_t t = 0; t < a.steps.size(); ++t)
      EXPECT_EQ(a.steps[t].action, b.steps[t].action) << plain[i]->name();
    const bool shows = plain[i]->name() != "forward";
    ASSERT_GT(e.scores.size(), 1u);
    EXPECT_EQ(e.scores[1].empty(), !shows) << plain[i]->name();
  }
}

// Fixed seeds of the two new policies (the pins of forward and greedy_oracle above are
// unchanged by them).
TEST(ReferencePolicies, PinnedDetectionsOfFrontierAndLookahead) {
  const std::vector<int> got = detections_on_fixed_seeds(fresh_planners<FrontierPlanner, LookaheadOraclePlanner>);
  // Road: lookahead_oracle (679) is far below forward's 1032 in this one episode: the
  // start lies 300 m from the road's east end and 700 m from its west end, three steps
  // of look-ahead see more poles east, and after the end every move back is over
  // ground already seen (docs/DESIGN.md, "Reference policies").
  const std::vector<int> pinned{100, 100, 616, 679, 966, 1100};
  EXPECT_EQ(got, pinned);
}
