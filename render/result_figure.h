// Result figures like the paper's Fig. 5: one column per layout.
//
// Promise: the figure has, top to bottom, the title (def.title, when set), a row of
// column titles (e.g. CIRCULAR), three rows of panels, the legends and the caption
// (def.caption, wrapped to the figure's width). Column c's panels: top, the environment
// map, the target environment and two dummy environments overlaid inside the column's
// view box (equal aspect; poles outside the box are clipped), over the layout's line
// (ResultColumn::geometry) drawn thin underneath, axes "x [m]" and "y [m]"; middle,
// detected landmarks % against the time step; bottom, localization accuracy % against
// the time step, one line per method (point t of a series is step t). The x axis runs
// from 0 to the longest series' last step; the y axis from 0 to a round value above the
// panel's largest value or band edge (at most 100 unless a value exceeds it), or
// def.y_max when set. A
// panel whose series are all empty is drawn with its axes and the message "no data"; an
// empty series in a panel with data is named in the panel ("no data: NAME"). Non-finite
// values leave gaps in a line. A series with a band (lo, hi) has it shaded in its colour
// (def.band_alpha) with its edges drawn thin, behind every line; a dashed series is drawn
// 2 steps on, 2 steps off. There is one legend for the whole figure, below the panels:
// the glyphs of the environment panels (and the layout lines, when a column has one),
// then the methods, each name once in the order of first appearance with its colour
// (the series' own, else palette(k) for the k-th name), dash and band. The size depends
// only on the input's counts and def, not on the back-end (see result_figure_size).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "render/canvas.h"
#include "render/image.h"

namespace amm {

struct MethodSeries {
  std::string name;            // display name, e.g. "LMD+RRT w/ adjust axis+origin"
  std::vector<double> values;  // per step 0..T, in percent
  // Line colour; unset: palette(index of the series in its panel).
  std::optional<Color> color;
  // A confidence band drawn shaded behind the line: lo[t] <= hi[t] per step (both
  // empty: no band; otherwise the same length as values).
  std::vector<double> lo, hi;
  // Dashed line (reference policies).
  bool dashed = false;
};

struct ResultColumn {
  std::string title;                              // e.g. "CIRCULAR"
  Box view{{400, 400}, {600, 600}};               // m: the environment panel's window (ROAD: a portion)
  std::vector<Vec2> map, target, dummy1, dummy2;  // poles of each environment
  // The layout's line (the road, the rectangle's perimeter; closed: back to the first
  // point), drawn thin under the poles and named `geometry_label` in the legend. Poles of
  // any set closer than geometry_hide_m to it are shown by the line alone (they stand too
  // close together to be drawn one by one at the panel's scale); 0 hides none.
  std::vector<Vec2> geometry;
  bool geometry_closed = false;
  double geometry_hide_m = 0;
  std::string geometry_label;
  std::vector<MethodSeries> detected;   // middle panel
  std::vector<MethodSeries> localized;  // bottom panel
};

struct ResultFigureInput {
  std::vector<ResultColumn> columns;
};

struct ResultFigureDef {
  int column_width = 440;       // px
  int title_height = 34;        // px: the column title row
  int env_height = 420;         // px: top panel (plot square inside)
  int plot_height = 300;        // px: each of the two curve panels
  double scale = 1;             // multiplies all fonts, markers and line widths
  std::optional<double> y_max;  // fixed y range for the curve panels
  std::string title;            // above the column titles (e.g. the run and its seed count)
  std::string caption;          // below the legend, wrapped (e.g. what the bands are)
  double band_alpha = 0.14;     // band fill opacity (its edges: 3x as opaque)
  std::string x_label = "t [steps]";
  std::string detected_label = "detected landmarks [%]";
  std::string localized_label = "localization accuracy [%]";
  std::string map_x_label = "x [m]";
  std::string map_y_label = "y [m]";
  std::string maps_heading = "Environment panels (top row)";
  std::string methods_heading = "Methods (middle and bottom rows)";
  std::string map_label = "Environment map";
  std::string target_label = "Target environment";
  std::string dummy1_label = "Dummy environment #1";
  std::string dummy2_label = "Dummy environment #2";
  Color map_color = {60, 60, 60};          // dots
  Color target_color = colors::red;        // rings
  Color dummy1_color = colors::green;      // pluses
  Color dummy2_color = colors::blue;       // crosses
  Color geometry_color = {150, 150, 150};  // the layout line
  Color background = colors::white;
};

// Pixel size of the figure: columns * column_width wide; title, column titles, the three
// panel rows (env_height + 2 * plot_height), legends and caption high.
PixelPoint result_figure_size(const ResultFigureInput& input, const ResultFigureDef& def = {});

// The plot rectangle (inside the frame) of a panel: row 0 environment, 1 detected,
// 2 localization.
PixelRect result_panel_plot(int column, int row, const ResultFigureDef& def = {});

// Draws the figure on `canvas` (resized to the figure; text queued): then render() it,
// or encode() it as PNG, SVG or PDF (render/figure_file.h). RenderError when there is no
// column.
void draw_result_figure(Canvas& canvas, const ResultFigureInput& input, const ResultFigureDef& def = {});

// The figure as an image; RenderError when there is no column. Without a canvas a default one is
// created for the call.
Image render_result_figure(const ResultFigureInput& input, const ResultFigureDef& def = {}, Canvas* canvas = nullptr);

}  // namespace amm
