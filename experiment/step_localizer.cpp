#include "experiment/step_localizer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/cancel.h"
#include "core/def_check.h"
#include "matching/map_matcher.h"

namespace amm {

StepLocalizer::StepLocalizer(const std::vector<std::unique_ptr<RansacLocalizer>>& maps, const LocalizationDef& def,
                             Rng rng, std::vector<std::uint8_t>& success, EpisodeRecord* record)
    : maps_(maps), def_(validated(def)), rng_(rng), success_(success), record_(record), tracks_(maps.size()) {
  if (def_.mode == LocalizationMode::Track) tracker_.emplace(maps_, def_.tracker());
}

bool StepLocalizer::track(std::size_t m, std::vector<PoseHypothesis>& out, int& bound) {
  Track& tr = tracks_[m];
  bound = -1;
  if (!tr.valid) return false;
  // Landmarks a hypothesis the last search did not keep may have gained since: the new
  // ones and those that moved.
  const double tol2 = kTrackingMoveTolerance * kTrackingMoveTolerance;
  int changed = 0;
  for (std::size_t k = 0; k < local_.size(); ++k) {
    const std::size_t id = static_cast<std::size_t>(ids_[k]);
    changed +=
        id >= tr.snapshot.size() || std::isnan(tr.snapshot[id].x) || (local_[k] - tr.snapshot[id]).norm2() > tol2;
  }
  const MapMatcher& matcher = maps_[m]->matcher();
  std::vector<PoseHypothesis> refined;
  refined.reserve(tr.hyps.size());
  int best = 0;
  for (const PoseHypothesis& h : tr.hyps) {
    refined.push_back(matcher.refine(h.pose, local_));
    best = std::max(best, refined.back().inliers);
  }
  bound = std::max(best, tr.unlisted + changed);
  tr.hyps = refined;
  // Strictly above the bound: no hypothesis outside the list can even tie the best.
  if (!(best > tr.unlisted + changed)) return false;
  out = rank_hypotheses(std::move(refined), local_, matcher.def());
  return true;
}

std::vector<PoseHypothesis> StepLocalizer::localize_map(std::size_t m, int rival, StepOutcome& o) {
  RansacStats stats;
  if (!def_.tracking || frame_moved_) {
    // Searched every step: with a rival, only for hypotheses that could rival it.
    ++o.searched;
    const int floor = rival > 0 ? contender_floor(maps_[m]->matcher().def(), rival, local_.size()) : 0;
    std::vector<PoseHypothesis> hyps = maps_[m]->localize(local_, rng_, stats, floor);
    o.lookups += stats.tests;
    return hyps;
  }
  std::vector<PoseHypothesis> hyps;
  if (local_.size() >= 2) {
    int bound = -1;
    const bool decided = track(m, hyps, bound);
    // Decided by its carried hypotheses, or unable to reach the rival's inliers (so it can
    // neither beat nor tie it): no search. Either way the stream stays aligned with the
    // draw the full search would have taken.
    if (decided || (rival > 0 && bound >= 0 && bound < rival)) {
      rng_.next_u64();
      if (!decided) {
        ++o.skipped;
        hyps.clear();
      }
      return hyps;
    }
  }
  // Searched without a floor: its own list bounds the map more tightly at later steps
  // (a floored search's threshold starts at the floor) than a floor saves now.
  ++o.searched;
  hyps = maps_[m]->localize(local_, rng_, stats);
  o.lookups += stats.tests;
  Track& tr = tracks_[m];
  tr.valid = !hyps.empty();
  if (tr.valid) {
    tr.hyps = hyps;
    // Every raw hypothesis not kept had fewer than the search's final threshold; every
    // refined one dropped had fewer than the contender floor of the refined best.
    const int floor = contender_floor(maps_[m]->matcher().def(), hyps.front().inliers, local_.size());
    tr.unlisted = std::max(stats.threshold, floor) - 1;
    const Vec2 none{std::numeric_limits<double>::quiet_NaN(), 0.0};
    const int count = ids_.empty() ? 0 : *std::max_element(ids_.begin(), ids_.end()) + 1;
    tr.snapshot.assign(static_cast<std::size_t>(count), none);
    for (std::size_t k = 0; k < local_.size(); ++k) tr.snapshot[static_cast<std::size_t>(ids_[k])] = local_[k];
  }
  return hyps;
}

void StepLocalizer::on_step(int, const World&, const Scan& scan, const Perception& perception,
                            const EpisodeStep& step) {
  throw_if_cancelled();           // a road test episode can run for seconds: Ctrl-C stops it at a step
  const Pose2& own = step.local;  // the robot's own pose in the local-map frame
  // Where the local-map frame lies in the world (pose = frame o own).
  const double ft = wrap_angle(step.pose.theta - own.theta);
  const Pose2 frame{step.pose.p - rotate(own.p, ft), ft};
  if (!have_frame_) {
    frame_ = frame;
    have_frame_ = true;
  } else if (!frame_moved_ && ((frame.p - frame_.p).norm() > kFrameTolerance ||
                               std::fabs(wrap_angle(frame.theta - frame_.theta)) > kFrameTolerance)) {
    frame_moved_ = true;  // odometry noise: from now on every map is searched every step
    tracks_.assign(maps_.size(), Track{});
  }
  local_.clear();
  ids_.clear();
  const bool track_mode = tracker_.has_value();
  const double r2 = def_.local_radius * def_.local_radius;
  const int recent = perception.local_map().scans() - def_.track_window_scans;  // mode track: seen after this scan
  const std::vector<Landmark>& landmarks = perception.local_map().landmarks();
  for (std::size_t i = 0; i < landmarks.size(); ++i) {
    const Landmark& l = landmarks[i];
    if (track_mode ? l.seen > recent : def_.local_radius <= 0 || (l.pos - own.p).norm2() <= r2) {
      local_.push_back(l.pos);
      ids_.push_back(static_cast<int>(i));
    }
  }
  StepOutcome o;
  o.local = static_cast<int>(local_.size());
  o.frame_moved = frame_moved_;
  std::vector<ScoredPose> on_prior;
  Pose2 tracked_pose;
  if (track_mode) {
    TrackerInput in;
    in.window = &local_;
    in.scan = &perception.local_map().last_estimates();
    in.rays = &scan;
    in.robot = own;
    in.noise = motion_noise_;
    const PoseTracker::Step r = tracker_->step(in, rng_);
    o.best_map = r.best_map;
    o.tied = r.tied;
    o.best = r.best;
    o.searched = r.searched;
    o.lookups = r.lookups;
    o.losses = r.losses;
    tracked_pose = r.pose;
    const PoseTracker::MapState& prior = tracker_->states().front();
    if (record_ && prior.tracking) on_prior.push_back({prior.pose, prior.hypothesis.score});
  } else {
    // The best hypothesis over all candidate maps (score, then lower RMS).
    int best_inliers = 0;  // of the maps looked at so far: the rival bound's B
    for (std::size_t m = 0; m < maps_.size(); ++m) {
      const int rival = def_.rival_bound && m > 0 ? best_inliers : 0;
      const std::vector<PoseHypothesis> hyps = localize_map(m, rival, o);
      if (!hyps.empty()) best_inliers = std::max(best_inliers, hyps.front().inliers);
      if (m == 0 && record_) {
        for (const PoseHypothesis& h : hyps) on_prior.push_back({h.pose.compose(own), h.score});
      }
      if (hyps.empty()) continue;
      const PoseHypothesis& h = hyps.front();
      if (o.best_map < 0 || h.score > o.best.score || (h.score == o.best.score && h.rms < o.best.rms)) {
        o.tied = o.best_map >= 0 && h.score == o.best.score && h.rms == o.best.rms;
        o.best = h;
        o.best_map = static_cast<int>(m);
      } else if (h.score == o.best.score && h.rms == o.best.rms) {
        o.tied = true;
      }
    }
  }
  if (o.best_map >= 0) o.estimate = track_mode ? tracked_pose : o.best.pose.compose(own);
  if (o.best_map == 0 && !o.tied) o.localized = (o.estimate.p - step.pose.p).norm() < def_.success_radius;
  const bool ok = o.localized;
  outcomes_.push_back(o);
  success_.push_back(ok);
  if (record_) {
    record_->history.poses.push_back(step.pose);
    std::vector<int> hit;
    std::vector<Vec2> ends;
    for (int k = 0; k < scan.rays(); ++k) {
      if (scan.hit(k)) hit.push_back(scan.pole[static_cast<std::size_t>(k)]);
      ends.push_back(scan.end_point(k));
    }
    std::sort(hit.begin(), hit.end());
    hit.erase(std::unique(hit.begin(), hit.end()), hit.end());
    record_->history.detected.push_back(std::move(hit));
    record_->history.rays.push_back(std::move(ends));
    record_->history.hypotheses.push_back(std::move(on_prior));
    record_->localized.push_back(ok);
    record_->estimates.push_back(o.best_map >= 0 && !o.tied ? o.estimate : Pose2{});
    record_->estimate_maps.push_back(o.best_map >= 0 && !o.tied ? o.best_map : -1);
    // The local-map frame is the odometry frame, whose origin is the start pose.
    const Pose2& start = record_->history.poses.front();
    std::vector<Vec2> local_world;
    local_world.reserve(landmarks.size());
    for (const Landmark& l : landmarks) local_world.push_back(start.apply(l.pos));
    record_->local_map.push_back(std::move(local_world));
  }
}

}  // namespace amm
