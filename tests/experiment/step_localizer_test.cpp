// The step localizer's tracking fast path against the full search (docs/LOCALIZATION.md,
// "Tracking"): the same success, best map and pose (within 1 cm) at every step of
// fixed-seed test episodes, with perfect odometry (where tracking skips most searches)
// and with odometry noise (where it must fall back); the same random stream; the same
// outcomes whatever the thread count; and the scenario key.
#include "experiment/step_localizer.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "core/parallel.h"
#include "episode/planner.h"
#include "experiment/experiment.h"
#include "support/episodes.h"
#include "tests/support/errors.h"

using namespace amm;

namespace {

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
  EpisodeRecord full_record, fast_record;  // what each drew on the a-priori map
};

// The fast paths under test: tracking alone, the rival bound alone, or both (the default).
LocalizationDef fast_paths(const Scenario& s, bool tracking, bool rival_bound) {
  LocalizationDef d = s.localization;
  d.tracking = tracking;
  d.rival_bound = rival_bound;
  return d;
}

// Test episode k of the random method, localized by the reference (every map searched,
// no floor) and by `fast` (default: tracking alone). `twin`: the first dummy map is a
// copy of the a-priori map (a rival as strong as the truth).
Pair play(const Scenario& s, const EnvironmentSet& envs, int k, const LocalizationDef* fast_def_in = nullptr,
          bool twin = false) {
  const LayoutDef& layout = s.layouts[0];
  const std::uint64_t seed = layout_seed(s, layout);
  std::vector<std::unique_ptr<RansacLocalizer>> maps;
  std::vector<int> ids = candidate_maps(s, envs, seed, k);
  if (twin) ids.at(1) = ids.at(0);
  maps.reserve(ids.size());
  for (const int id : ids) maps.push_back(std::make_unique<RansacLocalizer>(envs.train(id).map, s.localization.ransac));
  const LocalizationDef full_def = fast_paths(s, false, false);
  const LocalizationDef fast_def = fast_def_in ? *fast_def_in : fast_paths(s, true, false);
  Pair out;
  const Rng stream = Rng::stream(seed, "localize/random", static_cast<std::uint64_t>(k));
  StepLocalizer full(maps, full_def, stream, out.full_ok, &out.full_record);
  StepLocalizer fast(maps, fast_def, stream, out.fast_ok, &out.fast_record);
  test::TwoObservers both(full, fast);
  RandomPlanner planner;
  Rng start = Rng::stream(seed, "test-start", static_cast<std::uint64_t>(k));
  Rng rng = Rng::stream(seed, "test/random", static_cast<std::uint64_t>(k));
  run_episode(envs.test(k).map, method_setup(s, layout, "random"), planner, start, rng, &both);
  out.full = full.outcomes();
  out.fast = fast.outcomes();
  return out;
}

struct Agreement {
  long steps = 0, decisions = 0, within_1cm = 0, maps = 0, searched = 0, localized = 0, skipped = 0;
  std::uint64_t full_lookups = 0, fast_lookups = 0;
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
    a.skipped += g.skipped;
    a.full_lookups += f.lookups;
    a.fast_lookups += g.lookups;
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
Agreement agreement(const Scenario& s, const EnvironmentSet& envs, int episodes,
                    const LocalizationDef* fast = nullptr) {
  Agreement a;
  for (int k = 0; k < episodes; ++k) compare(play(s, envs, k, fast), a, "episode " + std::to_string(k));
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
  EXPECT_EQ(refused([](LocalizationDef& d) { d.dummy_maps = -1; }),
            "localization.dummy_maps must be in [0, 100], got -1");
  EXPECT_EQ(refused([](LocalizationDef& d) { d.local_radius = -2; }),
            "localization.local_radius must be at least 0 and finite, got -2");
  EXPECT_NE(refused([](LocalizationDef& d) { d.ransac.inlier_radius = 0; }).find("inlier_radius"), std::string::npos);
  EXPECT_EQ(refused([](LocalizationDef&) {}), "(no error)");
  OutputDef out;
  out.bootstrap_resamples = 0;
  EXPECT_EQ(test::error_of_type([&] { out.validate(); }),
            "output.bootstrap_resamples must be at least 1 and finite, got 0");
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
  // The rival bound's key, and the early comparison window's (output only).
  EXPECT_TRUE(def.localization.rival_bound);
  const Scenario r = load_scenario_text("layouts: [road]\nlocalization: {rival_bound: false}\n", "t.yaml");
  EXPECT_FALSE(r.localization.rival_bound);
  EXPECT_FALSE(load_scenario_text(to_yaml(r), "back.yaml").localization.rival_bound);
  EXPECT_THROW(load_scenario_text("layouts: [road]\nlocalization: {rival_bound: yes please}\n", "t.yaml"),
               ScenarioError);
  EXPECT_EQ(load_scenario_text("layouts: [road]\noutput: {early_steps: 30}\n", "t.yaml").output.early_steps, 30);
  try {
    load_scenario_text("layouts: [road]\noutput: {early_steps: -1}\n", "t.yaml");
    ADD_FAILURE() << "early_steps -1 accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("early_steps"), std::string::npos) << e.what();
  }
}

// The rival bound (docs/LOCALIZATION.md, "Rival bound"): a dummy map is looked at only for
// hypotheses that could rival the best of the maps before it.
TEST(StepLocalizer, RivalBoundAgreesWithTheReferenceForLessWork) {
  const Scenario s = road_scenario(40, 0);
  const EnvironmentSet envs = make_environment_set(s, s.layouts[0]);
  const LocalizationDef both = fast_paths(s, true, true), tracking = fast_paths(s, true, false);
  const Agreement a = agreement(s, envs, 4, &both);
  const Agreement t = agreement(s, envs, 4, &tracking);
  EXPECT_GE(a.within_1cm, 0.8 * static_cast<double>(a.steps));
  EXPECT_GT(a.localized, a.steps / 3);
  EXPECT_GT(a.skipped, 0);  // the skip path is taken
  // The work (landmark lookups of the searches), deterministic: a third below tracking's
  // alone at least (measured: 10.4 M against 19.6 M).
  EXPECT_LT(3 * a.fast_lookups, 2 * t.fast_lookups) << a.fast_lookups << " vs " << t.fast_lookups;
  EXPECT_LT(t.fast_lookups, t.full_lookups);
}

TEST(StepLocalizer, RivalBoundNeverTouchesTheAprioriMap) {
  // Tracking off, rival bound on: every map is searched at every step, the a-priori map
  // without a floor and with the reference's draw, so what it found (the hypotheses
  // figures draw) is the reference's bit for bit; only the dummies' searches differ.
  const Scenario s = road_scenario(30, 0);
  const EnvironmentSet envs = make_environment_set(s, s.layouts[0]);
  const LocalizationDef rival = fast_paths(s, false, true);
  std::uint64_t full = 0, fast = 0;
  for (int k = 0; k < 3; ++k) {
    const Pair p = play(s, envs, k, &rival);
    const auto& a = p.full_record.history.hypotheses;
    const auto& b = p.fast_record.history.hypotheses;
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t t = 0; t < a.size(); ++t) {
      ASSERT_EQ(a[t].size(), b[t].size()) << "episode " << k << " step " << t;
      for (std::size_t h = 0; h < a[t].size(); ++h) {
        EXPECT_EQ(a[t][h].pose, b[t][h].pose);
        EXPECT_EQ(a[t][h].score, b[t][h].score);
      }
      EXPECT_EQ(p.fast[t].searched, 3);
      EXPECT_EQ(p.fast[t].skipped, 0);
      full += p.full[t].lookups;
      fast += p.fast[t].lookups;
    }
  }
  EXPECT_LT(fast, full);
}

TEST(StepLocalizer, RivalBoundNeverSkipsARealRival) {
  // A dummy map that is a copy of the a-priori map rivals the truth at every step: it must
  // never be skipped, and it must keep the step from being called localized whenever it
  // ties (as the reference's twin does).
  Scenario s = road_scenario(30, 0);
  s.localization.dummy_maps = 1;
  const EnvironmentSet envs = make_environment_set(s, s.layouts[0]);
  const LocalizationDef both = fast_paths(s, true, true);
  long steps = 0, rival_seen = 0, ref_rival_seen = 0;
  for (int k = 0; k < 3; ++k) {
    const Pair p = play(s, envs, k, &both, true);
    for (std::size_t t = 0; t < p.fast.size(); ++t) {
      const StepOutcome &f = p.full[t], &g = p.fast[t];
      EXPECT_EQ(g.skipped, 0) << "episode " << k << " step " << t;
      if (g.local < 3) continue;
      ++steps;
      rival_seen += g.tied || g.best_map == 1;
      ref_rival_seen += f.tied || f.best_map == 1;
      if (g.tied) {
        EXPECT_FALSE(g.localized);
      }
    }
  }
  ASSERT_GT(steps, 40);
  // The twin wins or ties about as often as the reference's twin (the truth's RMS decides).
  EXPECT_GT(rival_seen, steps / 4) << rival_seen << " of " << steps;
  EXPECT_GT(ref_rival_seen, steps / 4) << ref_rival_seen << " of " << steps;
}
