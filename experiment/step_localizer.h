// Localization at every step of a test episode (docs/DESIGN.md, "Localization and
// metrics"; the tracking fast path: docs/LOCALIZATION.md, "Tracking").
//
// Promise: at each step the local map's landmarks (odometry frame; within
// LocalizationDef::local_radius of the robot when that is > 0) are matched against every
// candidate map (index 0: the a-priori map). The step is localized when the best
// hypothesis over all maps (score, then lower RMS; an exact tie between maps is not a
// success) lies on the a-priori map and puts the robot within success_radius of its true
// pose. Every random draw comes from the Rng given at construction, one per candidate map
// and step whether that map is searched or tracked, so an episode's localization is a
// pure function of (maps, episode, that stream), and a map searched at step t is searched
// with the very draw the reference (tracking off) uses at step t.
//
// Tracking (LocalizationDef::tracking, the default): each map carries the hypotheses of
// its last full search, re-refined on every step's local map, and a bound on the inliers
// of every hypothesis that search did not keep (its keep threshold, plus one for each
// local landmark that is new or has moved since). While the best carried hypothesis
// beats that bound the map is not searched; otherwise it is searched afresh
// (RansacLocalizer, the production full search). Carrying hypotheses is sound only
// while the odometry frame stays where it was in the world (perfect odometry): the
// observer checks that at every step (true pose composed with the inverse odometry
// pose, against step 0's) and, once the frame has moved (odometry noise), drops the
// tracks and searches every map at every step, exactly as the reference does. The true
// pose decides only that, never which hypothesis wins.
//
// Rival bound (LocalizationDef::rival_bound, the default): the maps are looked at in
// order, the a-priori map first, and a later map matters to the step only if it can
// rival the best hypothesis of the maps before it, with B inliers (beat it or tie it).
// With tracking, a map whose tracking bound (its best carried hypothesis re-scored, and
// the bound on every other) is below B is not searched that step. A map searched at
// every step (tracking off, or the frame has moved) is searched with the floor
// contender_floor(B) (HypothesisSearch: raw hypotheses below it are not kept; RANSAC's
// adaptive stop then asks for hypotheses of that size). The a-priori map is never
// bounded, so its hypotheses (what figures draw) do not depend on the option.
// docs/LOCALIZATION.md, "Rival bound".
//
// Mode track (LocalizationDef::mode, docs/LOCALIZATION.md "Drift localizer"): the local
// landmarks within track_window of the robot's own pose (local-map frame) go to a
// PoseTracker (matching/pose_tracker.h) over the same candidate maps; its answer decides
// the step as the best hypothesis does in mode global. tracking, rival_bound and
// local_radius are mode global's and are not read.
//
// Every mode reads the robot's own pose in the local-map frame (EpisodeStep::local: the
// odometry pose, or the registered one), so a hypothesis places the robot at
// hypothesis.compose(local).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "config/scenario.h"
#include "episode/episode.h"
#include "episode/episode_record.h"
#include "matching/pose_tracker.h"
#include "matching/ransac_localizer.h"

namespace amm {

// A landmark that moved less than this (m) since a map's last search counts as
// unchanged in the tracking bound (docs/LOCALIZATION.md, "Tracking").
inline constexpr double kTrackingMoveTolerance = 0.01;
// The odometry frame counts as fixed while it stays within these of step 0's (m, rad).
inline constexpr double kFrameTolerance = 1e-6;

// What one step decided (for tests and benchmarks).
struct StepOutcome {
  int best_map = -1;  // candidate map of the best hypothesis; -1: no hypothesis at all
  bool tied = false;  // another map's best has the same score and RMS
  bool localized = false;
  PoseHypothesis best;        // that hypothesis (the local frame in map best_map)
  Pose2 estimate;             // the robot pose it implies: best.pose.compose(odometry)
  int local = 0;              // local landmarks matched
  int searched = 0;           // candidate maps searched afresh at this step (the others tracked or skipped)
  int skipped = 0;            // of the others, maps neither searched nor tracked: they could not rival the best
  std::uint64_t lookups = 0;  // landmark lookups scoring the hypotheses of this step's searches (the work)
  bool frame_moved = false;   // the odometry frame has left step 0's place: tracking is off
  int losses = 0;             // mode track: tracks dropped at this step
};

class StepLocalizer final : public EpisodeObserver {
 public:
  // `maps`, `def`, `success` and `record` must outlive the observer; `record` may be null.
  StepLocalizer(const std::vector<std::unique_ptr<RansacLocalizer>>& maps, const LocalizationDef& def, Rng rng,
                std::vector<std::uint8_t>& success, EpisodeRecord* record);
  void on_step(int t, const World& world, const Scan& scan, const Perception& perception,
               const EpisodeStep& step) override;
  // Mode track: the odometry noise model that bounds each step's motion (default: exact).
  void set_motion_noise(const OdometryDef& def) { motion_noise_ = def; }

  // One entry per step seen so far.
  const std::vector<StepOutcome>& outcomes() const { return outcomes_; }

 private:
  // A candidate map's state between its full searches.
  struct Track {
    bool valid = false;
    std::vector<PoseHypothesis> hyps;  // the last search's list, each re-refined every step since
    int unlisted = 0;                  // inliers bound, at that search, of every hypothesis not in hyps
                                       // (hyps may be empty after a search with a floor)
    std::vector<Vec2> snapshot;        // by local-map index: the landmark as matched then (NaN: not matched)
  };
  // `rival`: the inliers of the best hypothesis of the maps before m, under the rival
  // bound (0: none).
  std::vector<PoseHypothesis> localize_map(std::size_t m, int rival, StepOutcome& o);
  // True when the carried hypotheses decide map m; `bound` is then, or otherwise, the most
  // inliers any hypothesis of map m can have (the carried ones re-scored, the bound on
  // the rest); -1 when nothing is carried.
  bool track(std::size_t m, std::vector<PoseHypothesis>& out, int& bound);

  const std::vector<std::unique_ptr<RansacLocalizer>>& maps_;
  const LocalizationDef& def_;
  Rng rng_;
  std::vector<std::uint8_t>& success_;
  EpisodeRecord* record_;
  std::vector<Vec2> local_;
  std::vector<int> ids_;  // local-map index of each entry of local_
  std::vector<Track> tracks_;
  std::optional<PoseTracker> tracker_;  // mode track
  OdometryDef motion_noise_;
  bool have_frame_ = false, frame_moved_ = false;
  Pose2 frame_;  // step 0's odometry frame in the world
  std::vector<StepOutcome> outcomes_;
};

}  // namespace amm
