// Figures of what the experiment runner produced: the bridge from eval's records and
// curves to the episode figure, the video and the result figure.
//
// Promise: an episode figure draws the recorded episode's history as is (hypotheses
// are robot poses on the a-priori map); the result figure's column for a layout shows the
// a-priori map of test environment 0, that environment (the target) and its first two
// dummy candidate maps, in a window of the layout and 20 m around it, at most 240 m across
// (the road: a portion), and one line per method with the paper's method names.
#pragma once

#include <string>
#include <vector>

#include "episode/episode_record.h"
#include "experiment/experiment.h"
#include "render/episode_figure.h"
#include "render/result_figure.h"

namespace amm {

// What the result figure's bands are, for its title or caption: "n = 1, no interval"
// for one replicate (no band is drawn), otherwise "mean of N seeds, 95 % bootstrap
// interval" (docs/DESIGN.md, "Statistics").
std::string interval_caption(const ExperimentResult& result);

// With one replicate no band is drawn (lo = hi = mean says nothing).
ResultFigureInput result_figure_input(const Scenario& s, const ExperimentResult& result);
// "n = 1, no interval", or "mean of N seeds, 95 % bootstrap interval".
std::string interval_caption(const ExperimentResult& result);
// The result figure's settings for `result`: its title (the scenario, the seed and
// test-episode counts, what the bands are), caption (what each row shows; LMD, ICS, RRF,
// NNQL and RRT spelled out); with one replicate the curve panels' x label says "n = 1,
// no interval".
ResultFigureDef result_figure_def(const Scenario& s, const ExperimentResult& result);
// The abbreviations of the figures spelled out, one sentence (for captions).
extern const char* const kFigureNames;

// What an episode figure or video draws of a recorded test episode: its history, the
// robot's own pose estimate per step (EpisodeStep::local mapped to the world by the start
// pose, the trace's frame_* columns) and the poles of its dummy candidate maps.
EpisodeHistory episode_figure_history(const Scenario& s, const LayoutDef& layout, const EpisodeRecord& record);
// The episode figure's definition: the paper's steps, and a caption naming the scenario,
// layout, test episode and method, with the abbreviations spelled out.
EpisodeFigureDef episode_figure_def(const Scenario& s, const LayoutDef& layout, const EpisodeRecord& record);

// What write_run_figures() wrote.
struct RunFigures {
  std::vector<std::string> files;
  std::vector<std::string> notes;  // e.g. a video codec fallback
};

// `amm run`'s figures in `dir`: fig5.png, fig5.svg and fig5.pdf (the same drawing; the
// vector files through the cairo canvas), and for each layout and method the episode
// figure (episodes/<layout>__<method>__test<K>.png) and video (.mp4, or the fallback
// codec's container) of the first s.output.episodes test episodes, replayed with the
// models under dir/models.
RunFigures write_run_figures(const std::string& dir, const Scenario& s, const ExperimentResult& result,
                             const RunOptions& options);

}  // namespace amm
