// The browser episode viewer (`amm render --html FILE`): one self-contained HTML page that
// plays a recorded test episode step by step.
//
// Promise: the page holds everything it shows (inline CSS, JavaScript and the episode's
// data as JSON; a Content-Security-Policy of default-src 'none' keeps the browser from
// loading anything, so it opens without a network). It is drawn from an EpisodeRecord as
// is, the record `amm render --trace` writes from the same replay, so its counters are
// the trace's columns: per step t the true pose (x, y, heading), the poles hit at t, the
// ray end points, the local map's landmarks (EpisodeRecord::local_map), the hypotheses on
// the a-priori map with their scores, `detected` (poles detected so far, of the
// environment's poles), `new_poles`, `localized` and the localizer's reported pose and map.
// Controls: a step slider (0..T), play/pause, previous/next, speed, view (the whole
// episode or following the robot) and one switch per layer. Element ids the browser test
// reads are listed in docs/RENDERING.md, "Episode viewer".
#pragma once

#include <string>

#include "episode/episode_record.h"

namespace amm {

struct EpisodeViewerDef {
  std::string title;          // shown at the top; empty: "<layout> / <method> / test <k>"
  std::string method_label;   // the figure label of the method, e.g. "LMD+RRT w/ adjust axis"
  double orf_range = 10;      // m: the range finder's range (the whole-episode view's margin)
  double success_radius = 1;  // m: the localization success radius (drawn around the robot)
};

// The episode's data as the page embeds it (JSON; documented in docs/RENDERING.md).
std::string episode_viewer_json(const EpisodeRecord& record, const EpisodeViewerDef& def);
// The whole page.
std::string episode_viewer_html(const EpisodeRecord& record, const EpisodeViewerDef& def);

}  // namespace amm
