// The training stages (learning/training.h): exploration codes in environment order for
// any thread count; Q-learning over one source equal to the single-source call, and over
// several sources each source's episodes in turn, starting where a model of that source
// alone starts them, with the reward hook's observer and reward in the loop.
#include "learning/training.h"

#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>
#include <vector>

#include "core/rng.h"
#include "episode/planner.h"
#include "sim/layout.h"
#include "vpr/place_classes.h"

using namespace amm;

namespace {

EnvironmentSet environments(LayoutType type, double scale, int train, std::uint64_t seed) {
  LayoutDef def;
  def.type = type;
  def.name = layout_type_name(type);
  if (type == LayoutType::Road) def.road_end_x = 200;
  if (type == LayoutType::Circular) def.radius *= scale;
  Rng rng = Rng::stream(seed, "prototype", 0);
  DomainShiftDef shift;
  shift.train_environments = train;
  shift.test_environments = 2;
  return EnvironmentSet(make_prototype(def, rng), shift, seed, 10.0);
}

EpisodeSetup setup(int steps, IcsMode mode = IcsMode::None) {
  EpisodeDef episode;
  episode.steps = steps;
  return make_episode_setup(0.1, RobotDef{}, ActionSetDef{}, episode, PerceptionDef{}, mode);
}

// Records each training episode's start pose and every reward; the reward is the
// episode's own plus 0.5 (so a test sees that it, not the episode's, reached the planner).
class Recorder final : public TrainingReward, private EpisodeObserver, private StepReward {
 public:
  ForEpisode begin(int k, std::uint64_t index) override {
    episodes.push_back({k, index});
    return {this, this};
  }
  std::vector<std::pair<int, std::uint64_t>> episodes;
  std::vector<Pose2> starts;
  long rewards = 0;

 private:
  void on_step(int t, const World&, const Scan&, const Perception&, const EpisodeStep& step) override {
    if (t == 0) starts.push_back(step.pose);
  }
  double reward(int, const EpisodeStep& step) override {
    ++rewards;
    return step.reward + 0.5;
  }
};

NnqlPlanner code_planner(int actions) { return NnqlPlanner("t", NnqlDef{}, StateKind::Code, actions, nullptr); }

}  // namespace

TEST(Training, ExplorationCodesDoNotDependOnTheThreadCount) {
  const EnvironmentSet envs = environments(LayoutType::Circular, 1.0, 10, 3);
  const EpisodeSetup s = setup(8, IcsMode::AxisOrigin);
  const std::vector<std::uint64_t> one = collect_descriptors(envs, s, 17, 1);
  EXPECT_EQ(one.size(), 10u * 9u);  // steps 0..8 of one episode per environment
  EXPECT_EQ(collect_descriptors(envs, s, 17, 2), one);
  EXPECT_NE(collect_descriptors(envs, s, 18, 2), one);
}

TEST(Training, OneSourceIsTheSingleSourceCall) {
  const EnvironmentSet envs = environments(LayoutType::Circular, 1.0, 12, 4);
  const EpisodeSetup s = setup(10);
  const int actions = ActionSet(s.actions).size();
  NnqlPlanner a = code_planner(actions), b = code_planner(actions);
  const TrainingStats sa = train_q(a, envs, s, 9, 2);
  const TrainingStats sb = train_q(b, {TrainingSource{&envs, s, 9, nullptr}}, 2);
  EXPECT_EQ(sa.episodes, 24);
  EXPECT_EQ(sa.episodes, sb.episodes);
  EXPECT_EQ(sa.steps, sb.steps);
  EXPECT_EQ(a.memory().items(), b.memory().items());
  EXPECT_EQ(a.updates(), b.updates());
  EXPECT_GT(a.memory().items(), 0u);
}

TEST(Training, SeveralSourcesTakeTurnsAndStartWhereEachAloneStarts) {
  const EnvironmentSet park = environments(LayoutType::Circular, 1.0, 6, 5);
  const EnvironmentSet road = environments(LayoutType::Road, 1.0, 6, 6);
  const EpisodeSetup s = setup(6);
  const int actions = ActionSet(s.actions).size();
  // Alone: each source's starts.
  std::vector<std::vector<Pose2>> alone;
  for (const auto& [envs, seed] : {std::pair{&park, 11ULL}, std::pair{&road, 12ULL}}) {
    Recorder r;
    NnqlPlanner p = code_planner(actions);
    train_q(p, *envs, s, seed, 2, nullptr, &r);
    alone.push_back(r.starts);
  }
  Recorder both;
  NnqlPlanner p = code_planner(actions);
  const TrainingStats stats = train_q(p, {TrainingSource{&park, s, 11, &both}, TrainingSource{&road, s, 12, &both}}, 2);
  EXPECT_EQ(stats.episodes, 2 * 2 * 6);
  ASSERT_EQ(both.starts.size(), 24u);
  for (std::size_t i = 0; i < 12; ++i) {
    EXPECT_EQ(both.starts[2 * i].p.x, alone[0][i].p.x) << "park episode " << i;
    EXPECT_EQ(both.starts[2 * i].p.y, alone[0][i].p.y) << "park episode " << i;
    EXPECT_EQ(both.starts[2 * i + 1].p.x, alone[1][i].p.x) << "road episode " << i;
    // The episode's environment and index as the source alone numbers them.
    EXPECT_EQ(both.episodes[2 * i].first, static_cast<int>(i % 6));
    EXPECT_EQ(both.episodes[2 * i].second, i);
    EXPECT_EQ(both.episodes[2 * i + 1].second, i);
  }
  EXPECT_EQ(both.rewards, stats.steps - 0) << "every step's reward came from the hook (no stays in these scenes)";
  // Sources with different numbers of training environments are refused.
  const EnvironmentSet fewer = environments(LayoutType::Road, 1.0, 5, 6);
  NnqlPlanner q = code_planner(actions);
  EXPECT_THROW(train_q(q, {TrainingSource{&park, s, 11, nullptr}, TrainingSource{&fewer, s, 12, nullptr}}, 1),
               std::invalid_argument);
  EXPECT_THROW(train_q(q, std::vector<TrainingSource>{}, 1), std::invalid_argument);
}
