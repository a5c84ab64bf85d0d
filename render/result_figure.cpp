#include "render/result_figure.h"

#include <algorithm>
#include <cmath>

#include "render/axes.h"

namespace amm {

namespace {

bool inside(const Box& b, Vec2 p) { return p.x >= b.lo.x && p.x <= b.hi.x && p.y >= b.lo.y && p.y <= b.hi.y; }

std::vector<Vec2> culled(const std::vector<Vec2>& pts, const Box& b) {
  std::vector<Vec2> out;
  for (const Vec2& p : pts)
    if (inside(b, p)) out.push_back(p);
  return out;
}

AxesStyle curve_style(const ResultFigureDef& def, const std::string& y_label) {
  AxesStyle st;
  st.scale = def.scale;
  st.x_label = def.x_label;
  st.y_label = y_label;
  st.max_x_ticks = 11;
  st.max_y_ticks = 10;
  return st;
}

// Left margin shared by all panels of a column, so their frames line up.
int column_left(const ResultFigureDef& def) { return axes_margins(curve_style(def, "y")).left; }

void draw_environment(Canvas& canvas, const PixelRect& plot, const ResultColumn& col, const ResultFigureDef& def) {
  AxesStyle st;
  st.scale = def.scale;
  Box view = col.view;
  if (!(view.hi.x > view.lo.x) || !(view.hi.y > view.lo.y)) view = {{400, 400}, {600, 600}};
  const double s = def.scale;
  const LegendEntry entries[] = {
      {def.map_label, def.map_color, false, Marker::dot, 4},
      {def.target_label, def.target_color, false, Marker::circle, 9},
      {def.dummy1_label, def.dummy1_color, false, Marker::plus, 8},
      {def.dummy2_label, def.dummy2_color, false, Marker::cross, 8},
  };
  std::vector<Vec2> all;
  for (const auto* v : {&col.map, &col.target, &col.dummy1, &col.dummy2}) all.insert(all.end(), v->begin(), v->end());
  // Room for the legend: extend the window upwards (up to half its height) until a
  // corner of the legend covers no pole.
  if (def.legend_room) {
    const double h = view.hi.y - view.lo.y;
    for (double g : {0.0, 0.08, 0.16, 0.24, 0.32, 0.4, 0.5}) {
      Box v = view;
      v.hi.y += g * h;
      const Axes probe(canvas, plot, v, true, st);
      if (probe.legend_corner(entries, culled(all, probe.view().view())).second == 0) {
        view = v;
        break;
      }
    }
  }
  Axes axes(canvas, plot, view, true, st);
  axes.begin();
  const Box cull = axes.view().view().grown(1.0);
  const std::vector<Vec2> map = culled(col.map, cull), target = culled(col.target, cull),
                          d1 = culled(col.dummy1, cull), d2 = culled(col.dummy2, cull);
  canvas.markers(d1, Marker::plus, 7 * s, def.dummy1_color, 1.2 * s);
  canvas.markers(d2, Marker::cross, 7 * s, def.dummy2_color, 1.2 * s);
  canvas.fill_circles_px(map, 1.9 * s, def.map_color);
  canvas.circles_px(target, 4.0 * s, def.target_color, 1.2 * s);
  axes.finish();
  axes.legend(entries, std::nullopt, culled(all, cull));
}

void draw_curves(Canvas& canvas, const PixelRect& plot, const std::vector<MethodSeries>& series,
                 const std::string& y_label, const ResultFigureDef& def) {
  const AxesStyle st = curve_style(def, y_label);
  std::size_t longest = 0;
  double vmax = 0;
  bool has_data = false;
  for (const MethodSeries& ms : series) {
    longest = std::max(longest, ms.values.size());
    for (double v : ms.values)
      if (std::isfinite(v)) {
        vmax = has_data ? std::max(vmax, v) : v;
        has_data = true;
      }
  }
  const double s = def.scale;
  std::vector<LegendEntry> legend;
  std::vector<Vec2> avoid;
  for (std::size_t i = 0; i < series.size(); ++i) {
    const MethodSeries& ms = series[i];
    bool any = false;
    for (std::size_t t = 0; t < ms.values.size(); ++t) {
      const double v = ms.values[t];
      if (!std::isfinite(v)) continue;
      any = true;
      const Vec2 p{static_cast<double>(t), v};
      // Points along each stretch too, so a legend box does not sit on a steep line.
      if (t > 0 && std::isfinite(ms.values[t - 1]))
        for (int k = 1; k < 4; ++k) avoid.push_back(Vec2{t - 1.0, ms.values[t - 1]} + (p - Vec2{t - 1.0, ms.values[t - 1]}) * (k / 4.0));
      avoid.push_back(p);
    }
    legend.push_back({any ? ms.name : ms.name + " (no data)", ms.color.value_or(palette(static_cast<int>(i))), true});
  }
  const double xmax = longest > 1 ? static_cast<double>(longest - 1) : 100;
  double ytop = 100;
  if (def.y_max && *def.y_max > 0) {
    ytop = *def.y_max;
  } else if (has_data && vmax > 0) {
    auto top_for = [&](double f) {
      const double t = nice_ceil(vmax * f);
      return std::max(vmax <= 100 ? std::min(t, 100.0) : t, 1.0);
    };
    ytop = top_for(1.05);
    // More headroom (up to 60%) when that lets the legend sit on no line.
    if (def.legend_room)
      for (double f : {1.05, 1.15, 1.3, 1.45, 1.6}) {
        const Axes probe(canvas, plot, {{0, 0}, {xmax, top_for(f)}}, false, st);
        if (probe.legend_corner(legend, avoid).second == 0) {
          ytop = top_for(f);
          break;
        }
      }
  }
  Axes axes(canvas, plot, {{0, 0}, {xmax, ytop}}, false, st);
  axes.begin();
  // Bands first, so that every line stays on top of every band.
  std::vector<Vec2> tris;
  for (std::size_t i = 0; i < series.size(); ++i) {
    const MethodSeries& ms = series[i];
    if (ms.lo.size() != ms.values.size() || ms.hi.size() != ms.values.size()) continue;
    tris.clear();
    for (std::size_t t = 1; t < ms.values.size(); ++t) {
      const double l0 = ms.lo[t - 1], h0 = ms.hi[t - 1], l1 = ms.lo[t], h1 = ms.hi[t];
      if (!std::isfinite(l0) || !std::isfinite(h0) || !std::isfinite(l1) || !std::isfinite(h1)) continue;
      const double x0 = static_cast<double>(t - 1), x1 = static_cast<double>(t);
      tris.insert(tris.end(), {{x0, l0}, {x1, l1}, {x1, h1}, {x0, l0}, {x1, h1}, {x0, h0}});
    }
    if (!tris.empty()) canvas.fill_triangles(tris, legend[i].color.with_alpha(0.2));
  }
  std::vector<Vec2> run;
  for (std::size_t i = 0; i < series.size(); ++i) {
    const MethodSeries& ms = series[i];
    const Color c = legend[i].color;
    run.clear();
    auto flush = [&] {
      if (run.size() == 1) canvas.fill_circles_px(run, 2.5 * s, c);
      if (run.size() > 1) canvas.polyline(run, c, 2.0 * s);
      run.clear();
    };
    for (std::size_t t = 0; t < ms.values.size(); ++t) {
      if (!std::isfinite(ms.values[t])) {
        flush();
        continue;
      }
      // Dashed: the stretches from step 4j to 4j + 2 are drawn, 4j + 2 to 4j + 4 not.
      if (ms.dashed && t % 4 == 3) {
        flush();
        continue;
      }
      run.push_back({static_cast<double>(t), ms.values[t]});
      if (ms.dashed && t % 4 == 2) flush();
    }
    flush();
  }
  axes.finish();
  if (!has_data)
    axes.message("no data");
  else
    axes.legend(legend, std::nullopt, avoid);
}

}  // namespace

PixelRect result_panel_plot(int column, int row, const ResultFigureDef& def) {
  const int x0 = column * def.column_width;
  if (row <= 0) {
    AxesStyle st;
    st.scale = def.scale;
    const AxesMargins m = axes_margins(st);
    const int left = column_left(def);
    return {x0 + left, def.title_height + m.top, def.column_width - left - m.right, def.env_height - m.top - m.bottom};
  }
  const AxesMargins m = axes_margins(curve_style(def, "y"));
  const int y0 = def.title_height + def.env_height + (row >= 2 ? def.plot_height : 0);
  return {x0 + m.left, y0 + m.top, def.column_width - m.left - m.right, def.plot_height - m.top - m.bottom};
}

PixelPoint result_figure_size(int columns, const ResultFigureDef& def) {
  return {static_cast<float>(std::max(columns, 0) * def.column_width),
          static_cast<float>(def.title_height + def.env_height + 2 * def.plot_height)};
}

Image render_result_figure(const ResultFigureInput& input, const ResultFigureDef& def, Canvas* canvas) {
  if (input.columns.empty()) throw RenderError("result figure: no column to draw");
  if (def.column_width < 120 || def.env_height < 100 || def.plot_height < 100 || def.title_height < 0)
    throw RenderError("result figure: panels too small (column_width >= 120, env_height and plot_height >= 100 px)");
  const PixelPoint size = result_figure_size(static_cast<int>(input.columns.size()), def);
  const int w = static_cast<int>(size.x), h = static_cast<int>(size.y);
  std::unique_ptr<Canvas> own;
  if (!canvas) {
    CanvasDef cd;
    cd.width = w;
    cd.height = h;
    own = make_canvas(cd);
    canvas = own.get();
  }
  canvas->resize(w, h);
  canvas->begin(def.background);
  for (std::size_t c = 0; c < input.columns.size(); ++c) {
    const ResultColumn& col = input.columns[c];
    if (!col.title.empty()) {
      TextStyle ts;
      ts.height_px = 15 * def.scale;
      ts.thickness = std::max(1, static_cast<int>(std::lround(2 * def.scale)));
      ts.h = HAlign::center;
      ts.v = VAlign::middle;
      const PixelRect top = result_panel_plot(static_cast<int>(c), 0, def);
      const double cx = top.x + top.w / 2.0;
      canvas->text({static_cast<float>(cx), static_cast<float>(def.title_height / 2.0 + 4 * def.scale)}, col.title, ts);
    }
    const int ci = static_cast<int>(c);
    draw_environment(*canvas, result_panel_plot(ci, 0, def), col, def);
    draw_curves(*canvas, result_panel_plot(ci, 1, def), col.detected, def.detected_label, def);
    draw_curves(*canvas, result_panel_plot(ci, 2, def), col.localized, def.localized_label, def);
  }
  return canvas->render();
}

}  // namespace amm
