#include "render/sweep_figure.h"

#include <algorithm>
#include <cmath>

#include "render/axes.h"

namespace amm {

namespace {

int header_height(const SweepFigureDef& def) {
  return def.title.empty() ? 0 : static_cast<int>(std::lround(30 * def.scale));
}
int footer_margin(const SweepFigureDef& def) { return static_cast<int>(std::lround(8 * def.scale)); }
double caption_cap(const SweepFigureDef& def) { return 9.5 * def.scale; }

AxesStyle panel_style(const SweepFigureDef& def, const std::string& y_label) {
  AxesStyle st;
  st.scale = def.scale;
  st.x_label = def.x_label;
  st.y_label = y_label;
  st.max_y_ticks = 10;
  return st;
}

AxesStyle legend_style(const SweepFigureDef& def) {
  AxesStyle st;
  st.scale = def.scale;
  st.legend_font_px = 10.5;
  return st;
}

// The methods, each name once in order of first appearance, with its colour and dash.
LegendBlock method_legend(const SweepFigureInput& in, const SweepFigureDef& def) {
  LegendBlock b;
  b.heading = def.methods_heading;
  for (const SweepColumn& col : in.columns)
    for (const auto* panel : {&col.top, &col.bottom})
      for (const SweepSeries& s : *panel) {
        if (std::any_of(b.entries.begin(), b.entries.end(), [&](const LegendEntry& e) { return e.label == s.name; }))
          continue;
        LegendEntry e;
        e.label = s.name;
        e.color = s.color.value_or(palette(static_cast<int>(b.entries.size())));
        e.dashed = s.dashed;
        e.marker = s.dashed ? Marker::circle : Marker::dot;
        e.marker_on_line = true;
        b.entries.push_back(e);
      }
  return b;
}

Color colour_of(const SweepSeries& s, const LegendBlock& legend) {
  if (s.color) return *s.color;
  for (const LegendEntry& e : legend.entries)
    if (e.label == s.name) return e.color;
  return palette(0);
}

std::vector<std::string> caption_lines(const SweepFigureInput& in, const SweepFigureDef& def) {
  if (def.caption.empty()) return {};
  const int width = static_cast<int>(in.columns.size()) * def.column_width;
  return wrap_text(def.caption, width - static_cast<int>(20 * def.scale), caption_cap(def));
}

int panels_bottom(const SweepFigureDef& def) { return header_height(def) + def.title_height + 2 * def.plot_height; }

int footer_height(const SweepFigureInput& in, const SweepFigureDef& def) {
  const double s = def.scale;
  const int width = static_cast<int>(in.columns.size()) * def.column_width - 2 * footer_margin(def);
  int h = static_cast<int>(std::lround(6 * s)) + legend_block_height(method_legend(in, def), width, legend_style(def));
  const std::size_t lines = caption_lines(in, def).size();
  if (lines) h += static_cast<int>(std::ceil(6 * s + lines * caption_cap(def) * 1.9));
  return h + static_cast<int>(std::lround(8 * s));
}

PixelRect panel_plot(int column, int row, const SweepFigureDef& def) {
  const AxesMargins m = axes_margins(panel_style(def, "y"));
  const int y0 = header_height(def) + def.title_height + row * def.plot_height;
  return {column * def.column_width + m.left, y0 + m.top, def.column_width - m.left - m.right,
          def.plot_height - m.top - m.bottom};
}

void draw_panel(Canvas& canvas, const PixelRect& plot, const std::vector<SweepSeries>& series,
                const std::string& y_label, const SweepFigureInput& in, const SweepFigureDef& def,
                const LegendBlock& legend) {
  const double s = def.scale;
  double vmax = 0;
  for (const SweepSeries& ss : series) {
    for (const double v : ss.values)
      if (std::isfinite(v)) vmax = std::max(vmax, v);
    if (ss.hi.size() == ss.values.size())
      for (const double v : ss.hi)
        if (std::isfinite(v)) vmax = std::max(vmax, v);
  }
  const double t = nice_ceil(vmax * 1.05);
  const double ytop = std::max(vmax <= 100 ? std::min(t, 100.0) : t, 1.0);
  const double x0 = in.x.front(), x1 = in.x.back();
  const double pad = x1 > x0 ? (x1 - x0) / 20 : 1.0;
  AxesStyle st = panel_style(def, y_label);
  st.x_ticks = in.x;  // the points are the ticks
  st.x_tick_labels = in.x_labels;
  Axes axes(canvas, plot, {{x0 - pad, 0}, {x1 + pad, ytop}}, false, st);
  axes.begin();
  const double cap_px = 4 * s;
  const ViewTransform& view = axes.view();
  for (const SweepSeries& ss : series) {
    const Color c = colour_of(ss, legend);
    const bool bars = ss.lo.size() == ss.values.size() && ss.hi.size() == ss.values.size();
    std::vector<Vec2> run;
    const auto flush = [&] {
      if (run.size() > 1) canvas.polyline(run, c, (ss.dashed ? 1.4 : 2.0) * s);
      run.clear();
    };
    for (std::size_t i = 0; i < ss.values.size(); ++i) {
      if (!std::isfinite(ss.values[i])) {
        flush();
        continue;
      }
      run.push_back({in.x[i], ss.values[i]});
      if (bars && std::isfinite(ss.lo[i]) && std::isfinite(ss.hi[i])) {
        const PixelPoint a = view.to_px({in.x[i], ss.lo[i]}), b = view.to_px({in.x[i], ss.hi[i]});
        canvas.line_px(a, b, c, 1.3 * s);
        for (const PixelPoint& e : {a, b})
          canvas.line_px({static_cast<float>(e.x - cap_px), e.y}, {static_cast<float>(e.x + cap_px), e.y}, c, 1.3 * s);
      }
    }
    flush();
    for (std::size_t i = 0; i < ss.values.size(); ++i) {
      if (!std::isfinite(ss.values[i])) continue;
      const PixelPoint p = view.to_px({in.x[i], ss.values[i]});
      canvas.marker_px(p, ss.dashed ? Marker::circle : Marker::dot, 7 * s, c, 1.5 * s);
    }
  }
  axes.finish();
}

void check_input(const SweepFigureInput& in) {
  if (in.columns.empty()) throw RenderError("sweep figure: no column to draw");
  if (in.x.empty()) throw RenderError("sweep figure: no point");
  if (in.x.size() != in.x_labels.size()) throw RenderError("sweep figure: x and x_labels differ in length");
  for (const SweepColumn& col : in.columns)
    for (const auto* panel : {&col.top, &col.bottom})
      for (const SweepSeries& ss : *panel)
        if (ss.values.size() != in.x.size())
          throw RenderError("sweep figure: series '" + ss.name + "' has " + std::to_string(ss.values.size()) +
                            " values for " + std::to_string(in.x.size()) + " points");
}

}  // namespace

PixelPoint sweep_figure_size(const SweepFigureInput& input, const SweepFigureDef& def) {
  const int width = static_cast<int>(input.columns.size()) * def.column_width;
  return {static_cast<float>(width),
          static_cast<float>(panels_bottom(def) + (input.columns.empty() ? 0 : footer_height(input, def)))};
}

void draw_sweep_figure(Canvas& canvas, const SweepFigureInput& input, const SweepFigureDef& def) {
  check_input(input);
  if (def.column_width < 120 || def.plot_height < 100 || def.title_height < 0)
    throw RenderError("sweep figure: panels too small (column_width >= 120, plot_height >= 100 px)");
  const PixelPoint size = sweep_figure_size(input, def);
  canvas.resize(static_cast<int>(size.x), static_cast<int>(size.y));
  canvas.begin(def.background);
  const double s = def.scale;
  const LegendBlock legend = method_legend(input, def);
  if (!def.title.empty())
    draw_title_text(canvas, {size.x / 2, static_cast<float>(header_height(def) / 2.0 + 3 * s)}, def.title, 13 * s, s);
  for (std::size_t c = 0; c < input.columns.size(); ++c) {
    const SweepColumn& col = input.columns[c];
    const int ci = static_cast<int>(c);
    const PixelRect top = panel_plot(ci, 0, def);
    draw_title_text(canvas,
                    {static_cast<float>(top.x + top.w / 2.0),
                     static_cast<float>(header_height(def) + def.title_height / 2.0 + 4 * s)},
                    col.title, 15 * s, s);
    draw_panel(canvas, top, col.top, def.top_label, input, def, legend);
    draw_panel(canvas, panel_plot(ci, 1, def), col.bottom, def.bottom_label, input, def, legend);
  }
  const AxesStyle ls = legend_style(def);
  const int w = static_cast<int>(size.x);
  const int x = footer_margin(def);
  int y = panels_bottom(def) + static_cast<int>(std::lround(6 * s));
  draw_footer_rule(canvas, x, w - x, y - 3 * s, s);
  draw_legend_block(canvas, {x, y, w - 2 * x, 0}, legend, ls);
  y += legend_block_height(legend, w - 2 * x, ls) + static_cast<int>(std::lround(6 * s));
  draw_caption_lines(canvas, x, y, caption_lines(input, def), caption_cap(def), s);
}

}  // namespace amm
