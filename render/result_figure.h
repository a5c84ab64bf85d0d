// Result figures like the paper's Fig. 5: one column per layout.
//
// Promise: column c has a title (e.g. CIRCULAR) and three panels: top, the environment
// map, the target environment and two dummy environments overlaid inside the column's
// view box (equal aspect; poles outside the box are clipped), with a legend; middle,
// detected-landmarks % against time step; bottom, localization accuracy % against time
// step, one line per method (point t of a series is step t) with a legend. The x axis runs
// from 0 to the longest series' last step; the y axis from 0 to a round value above the
// panel's largest value (at most 100 unless a value exceeds it), or def.y_max when set. A
// panel whose series are all empty is drawn with its axes and the message "no data"; an
// empty series in a panel with data is listed in the legend as "NAME (no data)". Non-finite
// values leave gaps in a line. A series with a band (lo, hi) has it shaded in its colour
// at 20 % opacity behind every line; a dashed series is drawn 2 steps on, 2 steps off. With legend_room (default) the environment window may be
// extended upwards and the y range raised so that the legend hides nothing. The figure is columns * column_width wide and
// title + environment + 2 plot rows high (see ResultFigureDef).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "render/canvas.h"
#include "render/image.h"
#include "core/geometry.h"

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
  std::string title;  // e.g. "CIRCULAR"
  Box view{{400, 400}, {600, 600}};  // m: the environment panel's window (ROAD: a portion)
  std::vector<Vec2> map, target, dummy1, dummy2;  // poles of each environment
  std::vector<MethodSeries> detected;   // middle panel
  std::vector<MethodSeries> localized;  // bottom panel
};

struct ResultFigureInput {
  std::vector<ResultColumn> columns;
};

struct ResultFigureDef {
  int column_width = 440;  // px
  int title_height = 34;   // px: the column title row
  int env_height = 420;    // px: top panel (plot square inside)
  int plot_height = 300;   // px: each of the two curve panels
  double scale = 1;        // multiplies all fonts, markers and line widths
  std::optional<double> y_max;  // fixed y range for the curve panels
  // Make room for legends: extend an environment window upwards (at most 50%) and a
  // curve panel's y range (at most 60% above its largest value, never past 100 when the
  // data stay below it) until a legend corner covers no pole or line.
  bool legend_room = true;
  std::string x_label = "time step";
  std::string detected_label = "#detected-landmarks [%]";
  std::string localized_label = "localization accuracy [%]";
  std::string map_label = "Environment map";
  std::string target_label = "Target environment";
  std::string dummy1_label = "Dummy environment #1";
  std::string dummy2_label = "Dummy environment #2";
  Color map_color = {60, 60, 60};          // dots
  Color target_color = colors::red;        // rings
  Color dummy1_color = colors::green;      // pluses
  Color dummy2_color = colors::blue;       // crosses
  Color background = colors::white;
};

// Pixel size of the figure for `columns` columns.
PixelPoint result_figure_size(int columns, const ResultFigureDef& def = {});

// The plot rectangle (inside the frame) of a panel: row 0 environment, 1 detected,
// 2 localization.
PixelRect result_panel_plot(int column, int row, const ResultFigureDef& def = {});

// The figure; RenderError when there is no column. Without a canvas a default one is
// created for the call.
Image render_result_figure(const ResultFigureInput& input, const ResultFigureDef& def = {}, Canvas* canvas = nullptr);

}  // namespace amm
