// Localization at every step of a test episode (docs/DESIGN.md, "Localization and
// metrics").
//
// Promise: at each step the local map's landmarks (odometry frame; within
// LocalizationDef::local_radius of the robot when that is > 0) are matched against every
// candidate map (index 0: the a-priori map). The step is localized when the best
// hypothesis over all maps (score, then lower RMS; an exact tie between maps is not a
// success) lies on the a-priori map and puts the robot within success_radius of its true
// pose. Every random draw comes from the Rng given at construction, so an episode's
// localization is a pure function of (maps, episode, that stream).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "agent/episode.h"
#include "eval/episode_record.h"
#include "eval/ransac_localizer.h"
#include "eval/scenario.h"

namespace amm {

class StepLocalizer final : public EpisodeObserver {
 public:
  // `maps`, `def`, `success` and `record` must outlive the observer; `record` may be null.
  StepLocalizer(const std::vector<std::unique_ptr<RansacLocalizer>>& maps, const LocalizationDef& def, Rng rng,
                std::vector<std::uint8_t>& success, EpisodeRecord* record);
  void on_step(int t, const World& world, const Scan& scan, const Perception& perception,
               const EpisodeStep& step) override;

 private:
  const std::vector<std::unique_ptr<RansacLocalizer>>& maps_;
  const LocalizationDef& def_;
  Rng rng_;
  std::vector<std::uint8_t>& success_;
  EpisodeRecord* record_;
  std::vector<Vec2> local_;
};

}  // namespace amm
