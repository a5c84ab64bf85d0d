#include "matching/pose_tracker.h"

#include <cmath>
#include <tuple>

#include "matching/scan_registration.h"

namespace amm {

void TrackerDef::validate() const {
  check_at_least(window_scans, 1, "localization.track_window_scans");
  check_at_least(min_inliers, 2, "localization.track_min_inliers");
  check_closed(min_score, 0, 1, "localization.track_min_score");
  check_at_least(evidence_steps, 1, "localization.track_evidence_steps");
  check_at_least(lost_after, 1, "localization.track_lost_after");
}

int contradictions(const std::vector<Vec2>& map, const Pose2& pose, const Scan& scan) {
  const int n = scan.rays();
  if (n == 0 || !(scan.resolution > 0)) return 0;
  const double reach = scan.max_range - kClearance;
  const bool full = std::fabs(n * scan.resolution - 2 * M_PI) < 1e-9;
  int count = 0;
  for (const Vec2& q : map) {
    const Vec2 d = pose.inverse_apply(q);
    const double r = d.norm();
    if (!(r < reach) || r < kClearance) continue;
    const long k = std::lround(std::atan2(d.y, d.x) / scan.resolution);
    bool through = true;
    for (long j = k - 1; j <= k + 1 && through; ++j) {
      // A full circle wraps; a partial scan has no ray outside [0, n): that says nothing.
      const long idx = full ? ((j % n) + n) % n : j;
      if (idx < 0 || idx >= n) {
        through = false;
        break;
      }
      const std::size_t u = static_cast<std::size_t>(idx);
      through = scan.valid[u] && scan.range[u] > r + kClearance;
    }
    count += through;
  }
  return count;
}

PoseTracker::PoseTracker(const std::vector<std::unique_ptr<RansacLocalizer>>& maps, const TrackerDef& def)
    : maps_(maps), def_(validated(def)), states_(maps.size()) {}

void PoseTracker::reset() {
  states_.assign(maps_.size(), MapState{});
  started_ = false;
}

bool PoseTracker::confirmed(const PoseHypothesis& h) const {
  return h.inliers >= def_.min_inliers && h.score >= def_.min_score;
}

void PoseTracker::record(MapState& s, int inliers) const {
  s.recent.push_back(inliers);
  s.evidence += inliers;
  while (static_cast<int>(s.recent.size()) > def_.evidence_steps) {
    s.evidence -= s.recent.front();
    s.recent.pop_front();
  }
}

bool PoseTracker::follow(std::size_t m, const TrackerInput& in) {
  MapState& s = states_[m];
  const MapMatcher& matcher = maps_[m]->matcher();
  // The motion since the previous step, in the robot's frame then.
  const Pose2 motion{last_robot_.inverse_apply(in.robot.p), wrap_angle(in.robot.theta - last_robot_.theta)};
  const Pose2 predicted = s.pose.compose(motion);
  const std::vector<Vec2>& scan = *in.scan;
  if (static_cast<int>(scan.size()) < def_.min_inliers) {  // nothing to tell: carry the prediction
    s.pose = predicted;
    record(s, 0);
    return true;
  }
  // A registration within the motion's gate, and when that is not confirmed one within a
  // gate kRetryScale times wider (a poor increment: a long move, a weak registration).
  // The prediction's uncertainty: the motion's, and at least the track's own.
  const double motion_t = std::max(in.noise.translation_noise * motion.p.norm(), kTrackSigmaFloor);
  const double motion_r = deg2rad(std::max(in.noise.rotation_noise_deg, kTrackAngleFloorDeg));
  const double sigma_m = matcher.def().inlier_radius / kInlierSigmas;
  double farthest = 0;
  for (const Vec2& p : scan) farthest = std::max(farthest, p.norm());
  for (const double scale : {1.0, kRetryScale}) {
    const double sigma_t = motion_t * scale, sigma_r = motion_r * scale;
    // The map landmarks an estimate's gate can reach.
    const double lever = farthest * sigma_r;
    const double reach = farthest + kGateSigmas * std::sqrt(sigma_t * sigma_t + lever * lever + sigma_m * sigma_m);
    thread_local std::vector<Vec2> near;
    near.clear();
    for (const Vec2& q : matcher.map()) {
      if ((q - predicted.p).norm2() <= reach * reach) near.push_back(q);
    }
    const ScanRegistration fit = register_scan_to_map(scan, near, predicted, sigma_t, sigma_r, sigma_m);
    PoseHypothesis h = matcher.evaluate(fit.pose, scan);
    if (!confirmed(h)) continue;
    s.pose = fit.pose;
    // The match as a hypothesis of the local-map frame in the map.
    h.pose = fit.pose.compose(in.robot.inverse());
    s.hypothesis = h;
    s.misses = 0;
    record(s, h.inliers - (in.rays ? contradictions(near, fit.pose, *in.rays) : 0));
    return true;
  }
  s.pose = predicted;
  record(s, 0);
  return ++s.misses < def_.lost_after;
}

PoseTracker::Step PoseTracker::step(const TrackerInput& in, Rng& rng) {
  Step out;
  for (std::size_t m = 0; m < maps_.size(); ++m) {
    MapState& s = states_[m];
    if (s.tracking && started_) {
      if (follow(m, in)) continue;
      ++out.losses;
      s = MapState{};  // lost: search again now
    }
    ++out.searched;
    const std::vector<Vec2>& window = *in.window;
    RansacStats stats;
    const std::vector<PoseHypothesis> hyps =
        window.size() >= 2 ? maps_[m]->localize(window, rng, stats) : std::vector<PoseHypothesis>{};
    out.lookups += stats.tests;
    if (!hyps.empty() && confirmed(hyps.front())) {
      s.tracking = true;
      s.hypothesis = hyps.front();
      s.pose = hyps.front().pose.compose(in.robot);
      s.misses = 0;
      record(s, hyps.front().inliers);
    }
  }
  last_robot_ = in.robot;
  started_ = true;
  // The answer: most evidence, then most inliers now, then lower RMS.
  const auto key = [](const MapState& x) {
    return std::make_tuple(x.evidence, x.hypothesis.inliers, -x.hypothesis.rms);
  };
  for (std::size_t m = 0; m < states_.size(); ++m) {
    const MapState& s = states_[m];
    if (!s.tracking) continue;
    if (out.best_map < 0) {
      out.best_map = static_cast<int>(m);
      continue;
    }
    const MapState& b = states_[static_cast<std::size_t>(out.best_map)];
    if (key(s) > key(b)) {
      out.best_map = static_cast<int>(m);
      out.tied = false;
    } else if (key(s) == key(b)) {
      out.tied = true;
    }
  }
  if (out.best_map >= 0) {
    const MapState& b = states_[static_cast<std::size_t>(out.best_map)];
    out.pose = b.pose;
    out.best = b.hypothesis;
  }
  if (out.tied) out.best_map = -1;
  return out;
}

}  // namespace amm
