// Episode figures like the paper's Fig. 3: a grid of frames at chosen steps, one legend
// of the glyphs and a caption below it.
//
// Promise: frame t shows, in world coordinates with axes "x [m]" and "y [m]", in this
// order: optionally the rays of step t, every pole as a small dot, the poles of the dummy
// maps that stand in none of the environment's places (farther than dummy_pole_gap_m
// from every pole) as small '+', every pole detected at any step 0..t with a ring around
// it, the true trajectory of steps 0..t, the robot's own estimated trajectory of steps
// 0..t (dashed) when the input has one that departs from the true one (by more than
// estimate_min_gap_m at some step of the episode), the pose hypotheses of step t whose
// score exceeds hypothesis_min_score as rings with a heading tick, coloured by score in
// three equal bins from the threshold to 1 (better: darker, drawn later), and on top the robot
// at step t (a disc with a heading line, so the heading stays visible over a hypothesis
// at the same pose); the title is "t = N". Requested steps outside 0..T (T =
// poses.size() - 1) are skipped; the grid holds the remaining frames in the order asked,
// `columns` per row (min(columns, frames) * frame_size wide, ceil(frames / columns) *
// frame_size high), and the figure adds below it (def.legend) one legend of the glyphs
// drawn in any frame and the caption (def.caption, wrapped). No step inside the episode
// is an error (RenderError), as are pole ids out of range. Every optional per-step
// vector may be shorter than the episode (missing steps: none).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/episode_history.h"
#include "core/geometry.h"
#include "render/canvas.h"
#include "render/image.h"

namespace amm {

// The input is an EpisodeHistory (core/episode_history.h): detected poles are drawn
// cumulatively; rays, when show_rays is set, from the robot: the area swept between
// neighbouring rays is shaded and outlined (the scan's contour); hypotheses when their
// score > hypothesis_min_score.

enum class EpisodeView {
  follow,  // a window of +-half_width around the robot at that step (default)
  fit,     // one window for all frames: every pose of the episode, grown by fit_margin
  fixed,   // fixed_view for all frames
};

struct EpisodeFigureDef {
  std::vector<int> steps = {1, 4, 6, 9, 19, 26, 28, 29, 31};  // the paper's Fig. 3
  int columns = 3;
  int frame_size = 400;  // px: one frame (plot, ticks, title), square
  EpisodeView view = EpisodeView::follow;
  double half_width = 40;                  // m: follow window (the paper's frames show 80 m)
  double fit_margin = 10;                  // m: fit window margin (the ORF range)
  Box fixed_view{{460, 460}, {540, 540}};  // m: used with EpisodeView::fixed
  bool show_rays = false;
  bool show_trajectory = true;
  bool show_counts = true;            // "detected k/N" in the frame's top-left corner
  bool legend = true;                 // the glyph legend and the caption below the grid
  std::string caption;                // below the legend, wrapped (e.g. the episode and the method)
  double hypothesis_min_score = 0.5;  // strictly greater is drawn
  int max_hypotheses = 50;            // the best ones by score, per frame
  double hypothesis_length_px = 10;   // heading tick beyond the ring, at frame_size 400
  double dummy_pole_gap_m = 0.5;      // a dummy-map pole this close to a pole is not drawn
  double estimate_min_gap_m = 0.05;   // the estimated trajectory is drawn past this gap

  Color background = colors::white;
  Color pole_color = {90, 90, 90};
  Color detected_color = colors::blue;
  Color trajectory_color = {120, 120, 120};
  Color robot_color = {20, 20, 20};
  // Hypotheses by score: the three bins, lowest first.
  Color hypothesis_colors[3] = {{253, 174, 97}, {230, 85, 13}, {165, 0, 38}};
  Color dummy_color = colors::green;
  Color estimate_color = colors::purple;
  Color ray_color = colors::orange.with_alpha(0.22);  // swept area (its contour: 3x as opaque)
};

// The steps of def.steps inside the episode, in the order drawn.
std::vector<int> episode_figure_steps(const EpisodeHistory& input, const EpisodeFigureDef& def);

// Draws the frame of `step` into `rect` of the canvas (shapes now, text queued for
// Canvas::render()). Does not clear the canvas.
void draw_episode_frame(Canvas& canvas, const PixelRect& rect, const EpisodeHistory& input, int step,
                        const EpisodeFigureDef& def);

// The world-to-pixel mapping of the plot inside the frame of `step` drawn in `rect` (for
// overlays and tests).
ViewTransform episode_frame_view(const PixelRect& rect, const EpisodeHistory& input, int step,
                                 const EpisodeFigureDef& def);

// One frame as an image of def.frame_size squared (the canvas is resized to it).
Image render_episode_frame(Canvas& canvas, const EpisodeHistory& input, int step, const EpisodeFigureDef& def);

// The whole grid's size (px) and the grid drawn on `canvas` (resized to it; text queued):
// then render() it, or encode() it as PNG, SVG or PDF (render/figure_file.h).
PixelPoint episode_figure_size(const EpisodeHistory& input, const EpisodeFigureDef& def);
void draw_episode_figure(Canvas& canvas, const EpisodeHistory& input, const EpisodeFigureDef& def = {});

// The whole grid as an image. Without a canvas, a default one is created for the call (about 40 ms
// of OSMesa set-up; pass one to draw many figures).
Image render_episode_figure(const EpisodeHistory& input, const EpisodeFigureDef& def = {}, Canvas* canvas = nullptr);

}  // namespace amm
