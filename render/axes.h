// Axes of a panel: grid, frame, ticks, tick labels, axis labels, title and legend.
//
// Promise: nice_ticks(lo, hi, n) returns every multiple of a 1-2-5 step (1, 2, 2.5, 5 x
// 10^k) inside [lo, hi] with at most n of them (at least two when the range allows);
// tick labels print as few decimals as the step needs ("460", "0.5"). An Axes maps a data
// box onto a plot rectangle (the inside of the frame; equal aspect for maps, free for
// curves); begin() draws the grid and leaves the canvas viewing the data, clipped to the
// plot; finish() unclips and draws the frame, the ticks and all labels outside the plot.
// Labels are placed in the margins that axes_margins() reserves.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "render/canvas.h"

namespace amm {

std::vector<double> nice_ticks(double lo, double hi, int max_ticks = 6);
// The tick step nice_ticks() uses for that range.
double nice_step(double lo, double hi, int max_ticks = 6);
// The smallest value of the form {1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6, 8} x 10^k that is >= v
// (v <= 0 gives 0; the list also has 9): a round upper end for a plot's y axis.
double nice_ceil(double v);
std::string format_tick(double v, double step);

struct AxesStyle {
  double scale = 1;            // multiplies font sizes, tick lengths and line widths
  double font_px = 11;         // cap height of tick labels at scale 1 (labels: x 1.1, title: x 1.35)
  double legend_font_px = 10;  // cap height of legend text at scale 1
  int max_x_ticks = 6;         // at most this many ticks per axis (fewer when the panel is small)
  int max_y_ticks = 6;
  // Explicit x ticks (e.g. a sweep's points) with their labels, same length, in place of
  // the 1-2-5 ticks; empty: nice_ticks().
  std::vector<double> x_ticks;
  std::vector<std::string> x_tick_labels;
  bool grid = true;     // light grid lines at the ticks
  std::string title;    // centred above the plot
  std::string x_label;  // centred below the tick labels
  std::string y_label;  // vertical, left of the tick labels
  Color frame_color = colors::black;
  Color grid_color = {232, 232, 232};
  // Fill inside the plot; transparent (the default) leaves the canvas background, which
  // saves a full-panel pass.
  Color background = {255, 255, 255, 0};
};

// Margins (px) around a plot rectangle that hold its ticks and labels.
struct AxesMargins {
  int left = 0, right = 0, top = 0, bottom = 0;
};
AxesMargins axes_margins(const AxesStyle& style);

struct LegendEntry {
  std::string label;
  Color color;
  bool line = true;  // a line sample; false: a marker sample
  Marker marker = Marker::dot;
  double marker_size_px = 6;  // at scale 1
  bool dashed = false;        // line sample: dashed
  double line_width_px = 2;   // line sample, at scale 1
  // Line sample: a shaded band of this colour behind it (alpha as given).
  std::optional<Color> band{};
  // Line sample: `marker` drawn on it too, at its left end (a robot and its heading) or,
  // with marker_repeat, at both ends (a trajectory's steps).
  bool marker_on_line = false;
  bool marker_repeat = false;
  // Marker sample: a second marker drawn over the first (e.g. a ring around a dot).
  std::optional<Marker> overlay{};
  Color overlay_color = colors::black;
  double overlay_size_px = 9;  // at scale 1
  // In a LegendBlock: this entry starts a new row (a group of its own).
  bool new_row = false;
};

// A legend outside the plots (one for a whole figure): an optional heading line, then
// the entries in equal columns of `column_width_px` (at scale 1; wider when a label would
// not fit, by an estimate of 0.9 cap heights a character), as many per row as fit in the
// block's width (at least one), row by row in order; an entry with new_row starts a row.
struct LegendBlock {
  std::string heading;
  std::vector<LegendEntry> entries;
  double column_width_px = 290;
};
// Its height (px) in a block `width` px wide; measured without a canvas, so a figure has
// the same size on every back-end.
int legend_block_height(const LegendBlock& block, int width, const AxesStyle& style);
// Draws the block with its top-left corner at rect.x, rect.y.
void draw_legend_block(Canvas& canvas, const PixelRect& rect, const LegendBlock& block, const AxesStyle& style);

// Bold text centred on `centre`, `cap_px` high (figure and column titles).
void draw_title_text(Canvas& canvas, PixelPoint centre, const std::string& text, double cap_px, double scale);
// A figure's footer: a thin light-grey rule from x0 to x1 at height y (above the legends).
void draw_footer_rule(Canvas& canvas, int x0, int x1, double y, double scale);
// Caption lines (wrap_text()) in dark grey from (x, y) down, `cap_px` high, 1.9 cap_px
// apart; returns the y below the last.
int draw_caption_lines(Canvas& canvas, int x, int y, const std::vector<std::string>& lines, double cap_px,
                       double scale);

// Lines of at most about `width` px of text of cap height `cap_px` (words kept whole;
// measured without a canvas, conservatively for both fonts).
std::vector<std::string> wrap_text(const std::string& text, int width, double cap_px);

enum class Corner { top_left, top_right, bottom_right, bottom_left };

class Axes {
 public:
  Axes(Canvas& canvas, const PixelRect& plot, const Box& data, bool equal_aspect, const AxesStyle& style);

  const ViewTransform& view() const { return view_; }
  const PixelRect& plot() const { return plot_; }

  void begin();
  void finish();
  // A legend inside the plot. Without a corner, the corner whose legend box covers the
  // fewest of the `avoid` points (data coordinates) wins; ties in the order top-left,
  // top-right, bottom-right, bottom-left. Call between begin() and finish() or after.
  void legend(std::span<const LegendEntry> entries, std::optional<Corner> corner = std::nullopt,
              std::span<const Vec2> avoid = {});
  // The corner legend() would choose and how many `avoid` points its box would cover.
  std::pair<Corner, std::size_t> legend_corner(std::span<const LegendEntry> entries, std::span<const Vec2> avoid) const;
  // A message centred in the plot (e.g. "no data").
  void message(const std::string& text);

 private:
  Canvas& canvas_;
  PixelRect plot_;
  ViewTransform view_;
  AxesStyle style_;
  PixelPoint legend_size(std::span<const LegendEntry> entries) const;
  PixelRect legend_box(Corner c, PixelPoint size) const;

  std::vector<double> xt_, yt_;
  double xstep_ = 1, ystep_ = 1;
};

}  // namespace amm
