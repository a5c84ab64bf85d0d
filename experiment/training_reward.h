// The localizing training rewards (nnql.reward = localization or mixed; docs/DESIGN.md,
// "Rewards").
//
// Promise: training episode `index` in training environment k is localized exactly as a
// test episode is (StepLocalizer: the same rule, mode and motion-noise bound), against
// the candidate maps {the layout's prototype (the a-priori map, the earlier domain every
// training environment was changed from), then localization.dummy_maps other training
// environments (never k)}, drawn from Rng::stream(seed, "train-dummy-maps", index); the
// localizer draws from Rng::stream(seed, "train-localize", index). A step's reward is
// then 1 / 0 (localized or not: `localization`) or the new poles plus
// localization_weight times that (`mixed`). So training stays one fixed-order sequence,
// a pure function of its inputs, and the model depends on the localization section
// (model_hash() includes it for these rewards).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "config/scenario.h"
#include "experiment/step_localizer.h"
#include "learning/training.h"
#include "sim/environment.h"

namespace amm {

class LocalizationReward final : public TrainingReward, private StepReward {
 public:
  // `s` and `envs` must outlive it; s.nnql.reward must not be detected.
  LocalizationReward(const Scenario& s, const EnvironmentSet& envs, std::uint64_t seed);
  ForEpisode begin(int k, std::uint64_t index) override;

  // Training steps seen and how many of them were localized (all episodes so far).
  long steps() const { return steps_; }
  long localized() const { return localized_; }
  // The dummy maps' training environments of the episode begun last.
  const std::vector<int>& dummy_ids() const { return ids_; }

 private:
  double reward(int t, const EpisodeStep& step) override;

  const Scenario& s_;
  const EnvironmentSet& envs_;
  std::uint64_t seed_;
  std::vector<std::unique_ptr<RansacLocalizer>> maps_;  // [0]: the prototype, kept across episodes
  std::vector<int> ids_;
  std::vector<std::uint8_t> success_;
  std::optional<StepLocalizer> localizer_;
  long steps_ = 0, localized_ = 0;
};

}  // namespace amm
