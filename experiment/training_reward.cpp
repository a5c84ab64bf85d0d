#include "experiment/training_reward.h"

#include <stdexcept>

#include "experiment/experiment.h"

namespace amm {

LocalizationReward::LocalizationReward(const Scenario& s, const EnvironmentSet& envs, std::uint64_t seed)
    : s_(s), envs_(envs), seed_(seed) {
  if (s.nnql.reward == NnqlReward::Detected) throw std::invalid_argument("LocalizationReward: nnql.reward is detected");
  maps_.push_back(std::make_unique<RansacLocalizer>(envs.prototype(), s.localization.ransac));
}

TrainingReward::ForEpisode LocalizationReward::begin(int k, std::uint64_t index) {
  localizer_.reset();
  maps_.resize(1);
  Rng rng = Rng::stream(seed_, "train-dummy-maps", index);
  ids_ = dummy_environments(s_, envs_, k, rng);
  for (const int id : ids_)
    maps_.push_back(std::make_unique<RansacLocalizer>(envs_.train(id).map, s_.localization.ransac));
  success_.clear();
  localizer_.emplace(maps_, s_.localization, Rng::stream(seed_, "train-localize", index), success_, nullptr);
  localizer_->set_motion_noise(s_.robot.odometry);
  return {&*localizer_, this};
}

double LocalizationReward::reward(int t, const EpisodeStep& step) {
  const bool ok = localizer_->outcomes()[static_cast<std::size_t>(t)].localized;
  ++steps_;
  localized_ += ok;
  const double hit = ok ? 1.0 : 0.0;
  if (s_.nnql.reward == NnqlReward::Localization) return hit;
  return step.reward + s_.nnql.localization_weight * hit;
}

}  // namespace amm
