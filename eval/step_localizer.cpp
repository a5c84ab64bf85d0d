#include "eval/step_localizer.h"

#include <algorithm>

namespace amm {

StepLocalizer::StepLocalizer(const std::vector<std::unique_ptr<RansacLocalizer>>& maps, const LocalizationDef& def,
                             Rng rng, std::vector<std::uint8_t>& success, EpisodeRecord* record)
    : maps_(maps), def_(def), rng_(rng), success_(success), record_(record) {}

void StepLocalizer::on_step(int, const World&, const Scan& scan, const Perception& perception, const EpisodeStep& step) {
  local_.clear();
  const double r2 = def_.local_radius * def_.local_radius;
  for (const Landmark& l : perception.local_map().landmarks()) {
    if (def_.local_radius <= 0 || (l.pos - step.odometry.p).norm2() <= r2) local_.push_back(l.pos);
  }
  // The best hypothesis over all candidate maps (score, then lower RMS).
  int best_map = -1;
  bool tied = false;
  PoseHypothesis best;
  std::vector<RecordedHypothesis> on_prior;
  for (std::size_t m = 0; m < maps_.size(); ++m) {
    const std::vector<PoseHypothesis> hyps = maps_[m]->localize(local_, rng_);
    if (m == 0 && record_) {
      for (const PoseHypothesis& h : hyps) on_prior.push_back({h.pose.compose(step.odometry), h.score});
    }
    if (hyps.empty()) continue;
    const PoseHypothesis& h = hyps.front();
    if (best_map < 0 || h.score > best.score || (h.score == best.score && h.rms < best.rms)) {
      tied = best_map >= 0 && h.score == best.score && h.rms == best.rms;
      best = h;
      best_map = static_cast<int>(m);
    } else if (h.score == best.score && h.rms == best.rms) {
      tied = true;
    }
  }
  bool ok = false;
  if (best_map == 0 && !tied) {
    const Pose2 estimate = best.pose.compose(step.odometry);
    ok = (estimate.p - step.pose.p).norm() < def_.success_radius;
  }
  success_.push_back(ok);
  if (record_) {
    record_->poses.push_back(step.pose);
    std::vector<int> hit;
    std::vector<Vec2> ends;
    for (int k = 0; k < scan.rays(); ++k) {
      if (scan.hit(k)) hit.push_back(scan.pole[static_cast<std::size_t>(k)]);
      ends.push_back(scan.end_point(k));
    }
    std::sort(hit.begin(), hit.end());
    hit.erase(std::unique(hit.begin(), hit.end()), hit.end());
    record_->detected.push_back(std::move(hit));
    record_->rays.push_back(std::move(ends));
    record_->hypotheses.push_back(std::move(on_prior));
    record_->localized.push_back(ok);
  }
}

}  // namespace amm
