// The localizing training rewards (experiment/training_reward.h; docs/DESIGN.md,
// "Rewards"): each training step's reward against a plain step localizer run beside the
// episode, the candidate maps, the model hash, and trained models that are byte-identical
// for any thread count and differ from the paper's reward.
#include "experiment/training_reward.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/rng.h"
#include "episode/planner.h"
#include "experiment/experiment.h"
#include "learning/model.h"
#include "support/episodes.h"
#include "support/scenario_support.h"

using namespace amm;

namespace {

// A drifting road (the drift scenario's noise and localizer), short episodes.
Scenario reward_scenario(NnqlReward reward) {
  Scenario s;
  s.name = "reward";
  s.seed = 7;
  LayoutDef road;
  road.type = LayoutType::Road;
  road.name = "road";
  road.road_end_x = 300;
  s.layouts = {road};
  s.domain_shift.train_environments = 24;
  s.domain_shift.test_environments = 6;
  s.episode.steps = 25;
  s.vpr.classes = 40;
  test::add_drift(s);
  s.localization.dummy_maps = 3;
  s.nnql.reward = reward;
  s.methods = {"random", "lmd_rrt_axis_origin"};
  return s;
}

// Random moves; remembers every reward it observes, by step.
class Recording final : public Planner {
 public:
  std::string name() const override { return "recording"; }
  int choose(const PlanContext& ctx, Rng& rng) override { return random_.choose(ctx, rng); }
  void observe(int, double reward) override { rewards.push_back(reward); }
  std::vector<double> rewards;

 private:
  RandomPlanner random_;
};

// The reward's observer sees the episode first; its StepReward is asked afterwards.
class Forward final : public StepReward {
 public:
  explicit Forward(StepReward& inner) : inner_(inner) {}
  double reward(int t, const EpisodeStep& step) override { return inner_.reward(t, step); }

 private:
  StepReward& inner_;
};

}  // namespace

TEST(TrainingReward, EachStepsRewardIsWhatAPlainLocalizerSaysOfIt) {
  for (const NnqlReward kind : {NnqlReward::Localization, NnqlReward::Mixed}) {
    Scenario s = reward_scenario(kind);
    s.localization.dummy_maps = 0;  // the a-priori map alone: the reference needs no draw
    s.nnql.localization_weight = 2.5;
    const EnvironmentSet envs = make_environment_set(s, s.layouts[0]);
    const EpisodeSetup setup = method_setup(s, s.layouts[0], "lmd_rrt_axis_origin");
    const std::uint64_t seed = 99;
    LocalizationReward reward(s, envs, seed);
    long localized = 0, steps = 0;
    for (int k = 0; k < 24; k += 2) {
      const std::uint64_t index = static_cast<std::uint64_t>(k) + 100;
      const TrainingReward::ForEpisode hook = reward.begin(k, index);
      ASSERT_NE(hook.observer, nullptr);
      ASSERT_NE(hook.reward, nullptr);
      // The reference: the test metric's localizer over the prototype, on the same stream.
      std::vector<std::unique_ptr<RansacLocalizer>> maps;
      maps.push_back(std::make_unique<RansacLocalizer>(envs.prototype(), s.localization.ransac));
      std::vector<std::uint8_t> ok;
      StepLocalizer plain(maps, s.localization, Rng::stream(seed, "train-localize", index), ok, nullptr);
      plain.set_motion_noise(s.robot.odometry);
      test::TwoObservers both(*hook.observer, plain);
      Forward forward(*hook.reward);
      Recording planner;
      Rng start = Rng::stream(3, "start", index), rng = Rng::stream(3, "rng", index);
      const Environment env = envs.train(k);
      const EpisodeTrace trace = run_episode(env.map, setup, planner, start, rng, &both, &forward);
      std::vector<double> want;
      for (std::size_t t = 1; t < trace.steps.size(); ++t) {
        if (trace.steps[t].action < 0) continue;  // stayed: nothing observed
        const double hit = plain.outcomes()[t].localized ? 1.0 : 0.0;
        localized += plain.outcomes()[t].localized;
        ++steps;
        want.push_back(kind == NnqlReward::Localization ? hit : trace.steps[t].reward + 2.5 * hit);
      }
      EXPECT_EQ(planner.rewards, want) << nnql_reward_name(kind) << " episode " << k;
    }
    EXPECT_EQ(reward.steps(), steps);
    EXPECT_EQ(reward.localized(), localized);
    // Under this drift most steps localize, not all: the reward is not a constant.
    EXPECT_GT(localized, steps / 2);
    EXPECT_LT(localized, steps);
  }
}

TEST(TrainingReward, DummyMapsAreOtherTrainingEnvironmentsFromTheEpisodesStream) {
  Scenario s = reward_scenario(NnqlReward::Mixed);
  const EnvironmentSet envs = make_environment_set(s, s.layouts[0]);
  for (const int dummies : {3, 23, 100}) {  // 23 = every other environment; 100 is clamped to 23
    s.localization.dummy_maps = dummies;
    LocalizationReward a(s, envs, 5), b(s, envs, 5);
    for (const int k : {0, 7, 23}) {
      a.begin(k, static_cast<std::uint64_t>(k));
      b.begin(k, static_cast<std::uint64_t>(k));
      const std::vector<int>& ids = a.dummy_ids();
      EXPECT_EQ(static_cast<int>(ids.size()), std::min(dummies, 23));
      EXPECT_EQ(std::count(ids.begin(), ids.end(), k), 0) << "the episode's own environment is no candidate";
      std::vector<int> sorted = ids;
      std::sort(sorted.begin(), sorted.end());
      EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());
      for (const int id : ids) {
        EXPECT_GE(id, 0);
        EXPECT_LT(id, 24);
      }
      EXPECT_EQ(ids, b.dummy_ids());
    }
  }
  s.localization.dummy_maps = 3;
  LocalizationReward a(s, envs, 5);
  a.begin(0, 1);
  const std::vector<int> first = a.dummy_ids();
  a.begin(0, 2);
  EXPECT_NE(a.dummy_ids(), first) << "each episode draws its own";
}

TEST(TrainingReward, TheModelHashHoldsTheLocalizationSectionOnlyWhenTheRewardLocalizes) {
  const Scenario detected = reward_scenario(NnqlReward::Detected);
  const Scenario mixed = reward_scenario(NnqlReward::Mixed);
  const LayoutDef& road = detected.layouts[0];
  const std::string m = "lmd_rrt_axis_origin";
  EXPECT_NE(model_hash(detected, road, m), model_hash(mixed, road, m));
  Scenario weighted = mixed;
  weighted.nnql.localization_weight = 3;
  EXPECT_NE(model_hash(weighted, road, m), model_hash(mixed, road, m));
  for (const Scenario& base : {detected, mixed}) {
    Scenario t = base;
    t.localization.success_radius = 0.5;
    if (base.nnql.reward == NnqlReward::Detected)
      EXPECT_EQ(model_hash(t, road, m), model_hash(base, road, m)) << "test-only for the paper's reward";
    else
      EXPECT_NE(model_hash(t, road, m), model_hash(base, road, m)) << "training localizes";
  }
  // At their defaults the keys are not in the hashed text (no existing hash changed).
  EXPECT_EQ(hashed_yaml(detected).find("  reward:"), std::string::npos);
  EXPECT_EQ(hashed_yaml(detected).find("localization_weight"), std::string::npos);
  EXPECT_NE(hashed_yaml(mixed).find("reward: mixed"), std::string::npos);
  // The resolved scenario names them and loads back equal.
  const std::string y = to_yaml(mixed);
  EXPECT_NE(y.find("reward: mixed"), std::string::npos);
  EXPECT_EQ(to_yaml(load_scenario_text(y, "resolved")), y);
}

TEST(TrainingReward, ModelsAreByteIdenticalForAnyThreadCountAndDifferFromThePapersReward) {
  const auto dir = std::filesystem::temp_directory_path() / ("amm_train_reward_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string m = "lmd_rrt_axis_origin";
  std::vector<std::string> models;
  for (const NnqlReward kind : {NnqlReward::Detected, NnqlReward::Localization, NnqlReward::Mixed}) {
    Scenario s = reward_scenario(kind);
    s.domain_shift.train_environments = 12;  // small: the suite also runs it under TSan
    s.episode.steps = 15;
    const std::string a = (dir / (std::string(nnql_reward_name(kind)) + "_1")).string();
    const std::string b = (dir / (std::string(nnql_reward_name(kind)) + "_2")).string();
    train_and_save(s, s.layouts[0], m, a, RunOptions{1, "", ""});
    train_and_save(s, s.layouts[0], m, b, RunOptions{2, "", ""});
    EXPECT_EQ(read_file(a), read_file(b)) << nnql_reward_name(kind);
    EXPECT_NO_THROW(load_model(a, model_hash(s, s.layouts[0], m)));
    models.push_back(read_file(a));
  }
  EXPECT_NE(models[0], models[1]);
  EXPECT_NE(models[0], models[2]);
  EXPECT_NE(models[1], models[2]);
  std::filesystem::remove_all(dir);
}
