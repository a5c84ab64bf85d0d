// Sweep figures (docs/SWEEPS.md): a metric with its confidence interval against the swept
// value, one column per layout.
//
// Promise: the figure has, top to bottom, the title (def.title, when set), a row of column
// titles, two rows of panels (top: def.top_label, e.g. the final detected landmarks %;
// bottom: def.bottom_label, e.g. the final localization accuracy %), one legend of the
// methods for the whole figure and the caption (wrapped). In a panel each series is a line
// through its points (x[i], values[i]) with a marker at each and, when the series has an
// interval (lo, hi of the same length as values), a vertical bar from lo[i] to hi[i] with
// short caps; non-finite values are left out. The x axis spans the points' x with a margin
// of a twentieth of their range on each side (one point: +-1) and its ticks are the
// points themselves, labelled x_labels[i]; the y axis runs from 0 to a round value above
// the largest value or bar end (at most 100 unless a value exceeds it). Dashed series
// (reference policies) are drawn dashed in the legend and with hollow markers. The size
// depends only on the input's counts and def, not on the back-end.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "render/canvas.h"
#include "render/color.h"

namespace amm {

struct SweepSeries {
  std::string name;                    // display name
  std::vector<double> values, lo, hi;  // per point (lo, hi: empty for no interval)
  std::optional<Color> color;          // unset: palette(index of the name in the legend)
  bool dashed = false;
};

struct SweepColumn {
  std::string title;                     // e.g. "CIRCULAR"
  std::vector<SweepSeries> top, bottom;  // the two panels
};

struct SweepFigureInput {
  std::vector<double> x;              // the points' positions on the x axis (increasing)
  std::vector<std::string> x_labels;  // the tick label of each point
  std::vector<SweepColumn> columns;
};

struct SweepFigureDef {
  int column_width = 400;  // px
  int title_height = 34;   // px: the column title row
  int plot_height = 280;   // px: each panel
  double scale = 1;
  std::string title, caption;
  std::string x_label = "value";
  std::string top_label = "detected at t = T [%]";
  std::string bottom_label = "localized at t = T [%]";
  std::string methods_heading = "Methods";
  Color background = colors::white;
};

PixelPoint sweep_figure_size(const SweepFigureInput& input, const SweepFigureDef& def = {});
// Draws the figure on `canvas` (resized to it); RenderError when there is no column or no
// point, x and x_labels differ in length, or a series has another number of values.
void draw_sweep_figure(Canvas& canvas, const SweepFigureInput& input, const SweepFigureDef& def = {});

}  // namespace amm
