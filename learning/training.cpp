#include "learning/training.h"

#include <chrono>
#include <stdexcept>

#include "core/cancel.h"
#include "core/parallel.h"
#include "core/progress.h"

namespace amm {

namespace {
class CodeCollector final : public EpisodeObserver {
 public:
  explicit CodeCollector(std::vector<std::uint64_t>& out) : out_(out) {}
  void on_step(int, const World&, const Scan&, const Perception& perception, const EpisodeStep&) override {
    out_.push_back(perception.code());
  }

 private:
  std::vector<std::uint64_t>& out_;
};
}  // namespace

std::vector<std::uint64_t> collect_descriptors(const EnvironmentSet& envs, const EpisodeSetup& setup,
                                               std::uint64_t seed, int threads, ProgressBar* progress) {
  const int n = envs.def().train_environments;
  std::vector<std::vector<std::uint64_t>> per_env(static_cast<std::size_t>(n));
  parallel_for(
      static_cast<std::size_t>(n), threads,
      [&](std::size_t k) {
        const Environment env = envs.train(static_cast<int>(k));
        RandomPlanner planner;
        Rng start = Rng::stream(seed, "explore-start", k);
        Rng rng = Rng::stream(seed, "explore", k);
        CodeCollector collector(per_env[k]);
        run_episode(env.map, setup, planner, start, rng, &collector);
      },
      progress);
  std::vector<std::uint64_t> codes;
  for (const auto& v : per_env) codes.insert(codes.end(), v.begin(), v.end());
  return codes;
}

TrainingStats train_q(NnqlPlanner& planner, const std::vector<TrainingSource>& sources, int epochs,
                      ProgressBar* progress) {
  const auto t0 = std::chrono::steady_clock::now();
  if (sources.empty()) throw std::invalid_argument("train_q: no training source");
  const int n = sources.front().envs->def().train_environments;
  for (const TrainingSource& src : sources) {
    if (src.envs->def().train_environments != n)
      throw std::invalid_argument("train_q: the sources have different numbers of training environments");
  }
  const auto layers = static_cast<std::uint64_t>(sources.size());
  TrainingStats stats;
  for (int epoch = 0; epoch < epochs; ++epoch) {
    for (int k = 0; k < n; ++k) {
      const auto index =
          static_cast<std::uint64_t>(epoch) * static_cast<std::uint64_t>(n) + static_cast<std::uint64_t>(k);
      for (std::uint64_t l = 0; l < layers; ++l) {
        throw_if_cancelled();
        const TrainingSource& src = sources[static_cast<std::size_t>(l)];
        const Environment env = src.envs->train(k);
        planner.set_training(true, static_cast<int>(index * layers + l));
        Rng start = Rng::stream(src.seed, "train-start", index);
        Rng rng = Rng::stream(src.seed, "train", index);
        const TrainingReward::ForEpisode hook = src.reward ? src.reward->begin(k, index) : TrainingReward::ForEpisode{};
        const EpisodeTrace trace = run_episode(env.map, src.setup, planner, start, rng, hook.observer, hook.reward);
        ++stats.episodes;
        stats.steps += static_cast<long>(trace.steps.size()) - 1;
        if (progress) progress->advance();
      }
    }
  }
  planner.set_training(false);
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

TrainingStats train_q(NnqlPlanner& planner, const EnvironmentSet& envs, const EpisodeSetup& setup, std::uint64_t seed,
                      int epochs, ProgressBar* progress, TrainingReward* reward) {
  return train_q(planner, {TrainingSource{&envs, setup, seed, reward}}, epochs, progress);
}

}  // namespace amm
