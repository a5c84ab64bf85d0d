// The step localizer's tracking fast path against the full search (docs/LOCALIZATION.md,
// "Tracking"): the same success, best map and pose (within 1 cm) at every step of
// fixed-seed test episodes, with perfect odometry (where tracking skips most searches)
// and with odometry noise (where it must fall back); the same random stream; the same
// outcomes whatever the thread count; and the scenario key.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "agent/planner.h"
#include "core/parallel.h"
#include "eval/runner/experiment.h"
#include "eval/runner/step_localizer.h"
#include "tests/support/errors.h"

using namespace amm;

namespace {

// Feeds one episode to two step localizers.
class Both final : public EpisodeObserver {
 public:
  Both(EpisodeObserver& a, EpisodeObserver& b) : a_(a), b_(b) {}
  void on_step(int t, const World& w, const Scan& s, const Perception& p, const EpisodeStep& e) override {
    a_.on_step(t, w, s, p, e);
    b_.on_step(t, w, s, p, e);
  }

 private:
  EpisodeObserver& a_;
  EpisodeObserver& b_;
};

Scenario road_scenario(int steps, double local_radius) {
  Scenario s;
  s.name = "tracking";
  s.seed = 5;
  LayoutDef road;
  road.type = LayoutType::Road;
  road.name = "road";
  road.road_end_x = 300;  // a shorter road: fast, still aliased along its length
  s.layouts = {road};
  s.domain_shift.train_environments = 20;
  s.domain_shift.test_environments = 8;
  s.episode.steps = steps;
  s.localization.local_radius = local_radius;
  return s;
}

struct Pair {
  std::vector<StepOutcome> full, fast;
  std::vector<std::uint8_t> full_ok, fast_ok;
};

// Test episode k of the random method, localized by the full search and by tracking.
Pair play(const Scenario& s, const EnvironmentSet& envs, int k) {
  const LayoutDef& layout = s.layouts[0];
  const std::uint64_t seed = layout_seed(s, layout);
  std::vector<std::unique_ptr<RansacLocalizer>> maps;
  for (const int id : candidate_maps(s, envs, seed, k)) {
    maps.push_back(std::make_unique<RansacLocalizer>(envs.train(id).map, s.localization.ransac));
  }
  LocalizationDef full_def = s.localization, fast_def = s.localization;
  full_def.tracking = false;
  fast_def.tracking = true;
  Pair out;
  const Rng stream = Rng::stream(seed, "localize/random", static_cast<std::uint64_t>(k));
  StepLocalizer full(maps, full_def, stream, out.full_ok, nullptr);
  StepLocalizer fast(maps, fast_def, stream, out.fast_ok, nullptr);
  Both both(full, fast);
  RandomPlanner planner;
  Rng start = Rng::stream(seed, "test-start", static_cast<std::uint64_t>(k));
  Rng rng = Rng::stream(seed, "test/random", static_cast<std::uint64_t>(k));
  run_episode(envs.test(k).map, method_setup(s, layout, "random"), planner, start, rng, &both);
  out.full = full.outcomes();
  out.fast = fast.outcomes();
  return out;
}

struct Agreement {
  long steps = 0, decisions = 0, within_1cm = 0, maps = 0, searched = 0, localized = 0;
};

// Compares step by step: the decisions (success, best map, tie) must agree at every
// step; the pose within 5 cm at every step and within 1 cm where `expect_pose` (the
// rate is checked by the callers: two least-squares fits of the same inliers from
// different starts may settle a centimetre or two apart on a local map whose landmarks
// lie ~4 cm from their poles, docs/LOCALIZATION.md).
void compare(const Pair& p, Agreement& a, const std::string& where) {
  ASSERT_EQ(p.full.size(), p.fast.size());
  ASSERT_EQ(p.full_ok.size(), p.fast_ok.size());
  for (std::size_t t = 0; t < p.full.size(); ++t) {
    const StepOutcome& f = p.full[t];
    const StepOutcome& g = p.fast[t];
    ++a.steps;
    a.localized += f.localized;
    EXPECT_EQ(f.searched, 3) << where;  // the reference searches every map
    a.maps += 3;
    a.searched += g.searched;
    const bool decided_alike = f.localized == g.localized && f.best_map == g.best_map && f.tied == g.tied;
    a.decisions += decided_alike;
    EXPECT_TRUE(decided_alike) << where << " step " << t << ": localized " << f.localized << "/" << g.localized
                               << ", map " << f.best_map << "/" << g.best_map << ", tied " << f.tied << "/" << g.tied;
    if (f.best_map >= 0 && g.best_map >= 0) {
      const double d = (f.estimate.p - g.estimate.p).norm();
      a.within_1cm += decided_alike && d < 0.01;
      EXPECT_LT(d, 0.05) << where << " step " << t;
      EXPECT_EQ(f.best.inliers, g.best.inliers) << where << " step " << t;
    } else {
      a.within_1cm += decided_alike;
    }
  }
}

// Test episodes 0..episodes-1 of `s` compared; every decision must agree.
Agreement agreement(const Scenario& s, const EnvironmentSet& envs, int episodes) {
  Agreement a;
  for (int k = 0; k < episodes; ++k) compare(play(s, envs, k), a, "episode " + std::to_string(k));
  EXPECT_EQ(a.decisions, a.steps);
  return a;
}

}  // namespace

TEST(StepLocalizer, TrackingAgreesWithTheFullSearchAndSkipsMostSearches) {
  const Scenario s = road_scenario(40, 0);
  const EnvironmentSet envs = make_environment_set(s, s.layouts[0]);
  const Agreement a = agreement(s, envs, 4);
  EXPECT_GE(a.within_1cm, 0.8 * static_cast<double>(a.steps));
  // Tracking must actually skip searches (an implementation that always searched would
  // agree trivially), and the episodes must localize (else agreement says little).
  EXPECT_LT(a.searched, a.maps / 2) << a.searched << " of " << a.maps << " maps searched";
  for (int k = 0; k < 1; ++k) {
    for (const StepOutcome& o : play(s, envs, k).fast) EXPECT_FALSE(o.frame_moved);  // perfect odometry
  }
  EXPECT_GT(a.localized, a.steps / 3);
}

TEST(StepLocalizer, WithOdometryNoiseEveryMapIsSearchedAsByTheReference) {
  // The frame drifts: carried hypotheses would be stale, so from the first step on
  // which the frame has moved tracking searches every map with the reference's draws,
  // and the outcomes are the reference's bit for bit.
  Scenario s = road_scenario(8, 0);
  s.robot.odometry.translation_noise = 0.005;
  s.robot.odometry.rotation_noise_deg = 0.1;
  const EnvironmentSet envs = make_environment_set(s, s.layouts[0]);
  const Pair p = play(s, envs, 0);
  int moved = 0;
  for (std::size_t t = 0; t < p.fast.size(); ++t) {
    const StepOutcome &f = p.full[t], &g = p.fast[t];
    EXPECT_EQ(g.frame_moved, t > 0) << "step " << t;  // every move is noisy
    moved += g.frame_moved;
    EXPECT_EQ(g.searched, 3) << "step " << t;
    EXPECT_EQ(f.localized, g.localized);
    EXPECT_EQ(f.best_map, g.best_map);
    EXPECT_EQ(f.best.inliers, g.best.inliers);
    EXPECT_EQ(f.best.rms, g.best.rms);
    EXPECT_EQ(f.estimate.p.x, g.estimate.p.x);
    EXPECT_EQ(f.estimate.p.y, g.estimate.p.y);
  }
  EXPECT_EQ(moved, static_cast<int>(p.fast.size()) - 1);
  EXPECT_EQ(p.full_ok, p.fast_ok);
}

TEST(StepLocalizer, WindowedLocalMapAgreesToo) {
  // With local_radius the matched landmarks leave the window: the bound must hold then too.
  const Scenario s = road_scenario(30, 20);
  const EnvironmentSet envs = make_environment_set(s, s.layouts[0]);
  agreement(s, envs, 3);
}

TEST(StepLocalizer, RefusesABadLocalizationDef) {
  const std::vector<std::unique_ptr<RansacLocalizer>> no_maps;
  std::vector<std::uint8_t> ok;
  auto refused = [&](auto edit) {
    LocalizationDef d;
    edit(d);
    return test::error_of_type([&] { StepLocalizer l(no_maps, d, Rng(1), ok, nullptr); });
  };
  EXPECT_EQ(refused([](LocalizationDef& d) { d.success_radius = 0; }),
            "localization.success_radius must be positive and finite, got 0");
  EXPECT_EQ(refused([](LocalizationDef& d) { d.dummy_maps = -1; }), "localization.dummy_maps must be in [0, 100], got -1");
  EXPECT_EQ(refused([](LocalizationDef& d) { d.local_radius = -2; }),
            "localization.local_radius must be at least 0 and finite, got -2");
  EXPECT_NE(refused([](LocalizationDef& d) { d.ransac.inlier_radius = 0; }).find("inlier_radius"), std::string::npos);
  EXPECT_EQ(refused([](LocalizationDef&) {}), "(no error)");
  OutputDef out;
  out.bootstrap_resamples = 0;
  EXPECT_EQ(test::error_of_type([&] { out.validate(); }), "output.bootstrap_resamples must be at least 1 and finite, got 0");
}

TEST(StepLocalizer, OutcomesDoNotDependOnTheThreadCount) {
  const Scenario s = road_scenario(25, 0);
  const EnvironmentSet envs = make_environment_set(s, s.layouts[0]);
  auto run = [&](int threads) {
    std::vector<Pair> out(6);
    parallel_for(out.size(), threads, [&](std::size_t k) { out[k] = play(s, envs, static_cast<int>(k)); });
    return out;
  };
  const std::vector<Pair> one = run(1), two = run(2);
  for (std::size_t k = 0; k < one.size(); ++k) {
    ASSERT_EQ(one[k].fast.size(), two[k].fast.size());
    EXPECT_EQ(one[k].fast_ok, two[k].fast_ok);
    for (std::size_t t = 0; t < one[k].fast.size(); ++t) {
      const StepOutcome &a = one[k].fast[t], &b = two[k].fast[t];
      EXPECT_EQ(a.best_map, b.best_map);
      EXPECT_EQ(a.searched, b.searched);
      EXPECT_EQ(a.best.inliers, b.best.inliers);
      EXPECT_EQ(a.best.rms, b.best.rms);  // bit for bit
      EXPECT_EQ(a.estimate.p.x, b.estimate.p.x);
      EXPECT_EQ(a.estimate.p.y, b.estimate.p.y);
      EXPECT_EQ(a.estimate.theta, b.estimate.theta);
    }
  }
}

TEST(StepLocalizer, SearchesUseTheReferenceDraws) {
  // Tracking takes one draw per map and step whether it searches or not, so a step at
  // which it searches every map is the reference's step bit for bit.
  const Scenario s = road_scenario(30, 0);
  const EnvironmentSet envs = make_environment_set(s, s.layouts[0]);
  int later = 0;
  for (int k = 0; k < 3; ++k) {
    const Pair p = play(s, envs, k);
    for (std::size_t t = 0; t < p.fast.size(); ++t) {
      const StepOutcome &f = p.full[t], &g = p.fast[t];
      if (t == 0) {
        EXPECT_EQ(g.searched, 3);  // nothing to track yet
      }
      if (g.searched != 3) continue;
      later += t > 0;
      EXPECT_EQ(f.best_map, g.best_map);
      EXPECT_EQ(f.best.inliers, g.best.inliers);
      EXPECT_EQ(f.best.rms, g.best.rms);
      EXPECT_EQ(f.best.pose.p.x, g.best.pose.p.x);
      EXPECT_EQ(f.best.pose.theta, g.best.pose.theta);
    }
  }
  EXPECT_GT(later, 0);
}

TEST(StepLocalizer, ScenarioKey) {
  const Scenario def = load_scenario_text("layouts: [road]\n", "t.yaml");
  EXPECT_TRUE(def.localization.tracking);
  const Scenario off = load_scenario_text("layouts: [road]\nlocalization: {tracking: false}\n", "t.yaml");
  EXPECT_FALSE(off.localization.tracking);
  const std::string y = to_yaml(off);
  EXPECT_NE(y.find("tracking: false"), std::string::npos) << y;
  EXPECT_FALSE(load_scenario_text(y, "back.yaml").localization.tracking);
  EXPECT_THROW(load_scenario_text("layouts: [road]\nlocalization: {tracking: 1}\n", "t.yaml"), ScenarioError);
}
