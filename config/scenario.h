// Scenario files: a strict YAML loader that fills each module's config struct.
//
// Promise: load_scenario_*() either returns a complete, range-checked Scenario or throws
// ScenarioError whose message is one line "FILE:LINE:COL: what was wrong, what was
// expected" (an unknown key names the closest known key). Overrides ("key.path=value",
// the CLI's --set) are applied to the YAML tree before validation, so they are checked
// exactly like the file; an error in one names "--set key.path=value". Sizes that would
// exhaust memory are rejected. to_yaml() writes a scenario that loads back equal.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/error.h"
#include "episode/action_set.h"
#include "episode/episode.h"
#include "episode/reference_planners.h"
#include "learning/nnql.h"
#include "matching/pose_tracker.h"
#include "matching/ransac_def.h"
#include "perception/perception.h"
#include "sim/environment.h"
#include "sim/layout.h"
#include "sim/robot.h"
#include "vpr/place_classes.h"
#include "vpr/rrf.h"

namespace amm {

struct OutputDef {
  std::string dir;   // default: out/<scenario name>
  int episodes = 1;  // episode figures/videos per layout and method
  // Methods every other method is compared against in comparisons.csv, besides
  // `random` (when it is run). Each must be one of the scenario's methods.
  std::vector<std::string> baselines;
  // Resamples of the paired bootstrap behind comparisons.csv (docs/DESIGN.md,
  // "Statistics").
  int bootstrap_resamples = 10000;
  // Comparisons also over the window `early`: the mean over steps 0..early_steps (the
  // curves' rising phase; the "t = 0..30"); 0 (default): no such window.
  int early_steps = 0;
  // Throws InputError unless episodes is in [0, 1000], bootstrap_resamples at least 1 and
  // early_steps at least 0
  // (the loader asks for [100, 10^6]). Baselines are checked against the methods by the
  // loader.
  void validate() const;
};

// How test episodes are localized and scored.
enum class LocalizationMode { Global, Track };
const char* localization_mode_name(LocalizationMode m);  // "global", "track"

struct LocalizationDef {
  RansacDef ransac;
  double success_radius = 1.0;  // m: a step is localized when the position error is below
  // Candidate maps besides the a-priori map: other training environments of the same
  // layout (the paper's "dummy environments"). A step is localized only when the best
  // hypothesis over all candidates lies on the a-priori map (a tie with a dummy map is
  // ambiguous: not localized) and within success_radius.
  int dummy_maps = 2;
  // The local map matched at a step: its landmarks within this distance (m) of the
  // robot's odometry pose; 0 (default): the whole local map, as the paper matches "the
  // latest local map". The matcher's cost grows with the landmarks it scores; a radius
  // (e.g. 20 m) is faster but sees less of the map (measured in docs/RESULTS.md).
  double local_radius = 0.0;
  // Tracking (the fast path, experiment/step_localizer.h): a candidate map is searched afresh
  // only when the hypotheses carried from its last search, re-refined on today's local
  // map, could have been caught up by one that search did not keep; false: every map
  // is searched at every step (the reference). docs/LOCALIZATION.md, "Tracking".
  bool tracking = true;
  // Rival bound (experiment/step_localizer.h): a candidate map after the first is looked
  // at only for hypotheses that could rival the best of the maps before it (a raw
  // hypothesis needs the contender floor of that best); a map whose carried bound is
  // below that floor is not searched at all. It never touches the a-priori map (map 0,
  // looked at first); false: every map is searched without a floor (the reference).
  // docs/LOCALIZATION.md, "Rival bound".
  bool rival_bound = true;
  // How a step is localized (docs/LOCALIZATION.md): global, the paper's reading (the
  // whole local map, or its local_radius window, matched against every candidate map at
  // every step; tracking and rival_bound are its fast paths); track, the drift
  // localizer (matching/pose_tracker.h: a global search of the window until a hypothesis
  // is confirmed, then a track per candidate map corrected near its prediction, evidence
  // over steps, re-localization after a loss).
  LocalizationMode mode = LocalizationMode::Global;
  // The drift localizer's parameters (mode track; keys track_*): TrackerDef's.
  int track_window_scans = TrackerDef{}.window_scans;
  int track_min_inliers = TrackerDef{}.min_inliers;
  double track_min_score = TrackerDef{}.min_score;
  int track_evidence_steps = TrackerDef{}.evidence_steps;
  int track_lost_after = TrackerDef{}.lost_after;
  TrackerDef tracker() const {
    return {track_window_scans, track_min_inliers, track_min_score, track_evidence_steps, track_lost_after};
  }
  // Throws InputError unless the RANSAC parameters are valid, success_radius is positive,
  // dummy_maps in [0, 100], local_radius at least 0 and the tracker's values valid.
  void validate() const;
};

struct Scenario {
  std::string name = "quick";
  std::uint64_t seed = 1;
  // Replicates: replicate k (0-based) runs everything with seed + k (docs/DESIGN.md,
  // "Statistics"); curves are means over replicates with 95 % bootstrap intervals.
  int seeds = 1;
  std::vector<LayoutDef> layouts;  // at least one; names unique
  DomainShiftDef domain_shift;
  RobotDef robot;
  EpisodeDef episode;
  ActionSetDef actions;
  // local_map, ics, descriptor; the pole radius, ICS range and ICS mode here are unused
  // (not keys): episode_setup() derives them (make_episode_setup, episode/episode.h).
  PerceptionDef perception;
  PlaceClassesDef vpr;
  RrfDef rrf;
  NnqlDef nnql;
  LocalizationDef localization;
  ReferenceDef reference;  // the reference policies' settings (episode/reference_planners.h)
  std::vector<std::string> methods{"random"};
  OutputDef output;

  // The episode setup for one of this scenario's layouts and an ICS mode (a method's).
  EpisodeSetup episode_setup(const LayoutDef& layout, IcsMode mode) const;
  // The simulated world of one of its layouts (pole and robot radius), as episodes use it.
  WorldDef world_def(const LayoutDef& layout) const;
};

struct ScenarioError : InputError {
  using InputError::InputError;
  ScenarioError(const std::string& msg, int override_index) : InputError(msg), override_index(override_index) {}
  // >= 0: the message names that override (of those the loader was given, "--set ...");
  // else a place in the text or the file.
  int override_index = -1;
};

Scenario load_scenario_file(const std::string& path, const std::vector<std::string>& overrides = {});
// `origin` names the text in messages and is the base for relative file paths.
Scenario load_scenario_text(const std::string& text, const std::string& origin,
                            const std::vector<std::string>& overrides = {});
// The built-in quick scenario (the text of scenarios/quick.yaml, compiled in).
Scenario builtin_scenario(const std::vector<std::string>& overrides = {});
const std::string& builtin_scenario_text();

std::string to_yaml(const Scenario& s);
// to_yaml(s) without the keys added after results were pinned while they hold their
// defaults (Field::hashed_at_default, config/fields.h): the text the stage and model
// hashes read, so a new key at its default leaves every existing hash as it was.
std::string hashed_yaml(const Scenario& s);

}  // namespace amm
