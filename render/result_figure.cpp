#include "render/result_figure.h"

#include <algorithm>
#include <cmath>

#include "render/axes.h"

namespace amm {

namespace {

bool inside(const Box& b, Vec2 p) { return p.x >= b.lo.x && p.x <= b.hi.x && p.y >= b.lo.y && p.y <= b.hi.y; }

AxesStyle curve_style(const ResultFigureDef& def, const std::string& y_label) {
  AxesStyle st;
  st.scale = def.scale;
  st.x_label = def.x_label;
  st.y_label = y_label;
  st.max_x_ticks = 11;
  st.max_y_ticks = 10;
  return st;
}

AxesStyle map_style(const ResultFigureDef& def) {
  AxesStyle st;
  st.scale = def.scale;
  st.x_label = def.map_x_label;
  st.y_label = def.map_y_label;
  return st;
}

// Left margin shared by all panels of a column, so their frames line up.
int column_left(const ResultFigureDef& def) { return axes_margins(curve_style(def, "y")).left; }

int header_height(const ResultFigureDef& def) {
  return def.title.empty() ? 0 : static_cast<int>(std::lround(30 * def.scale));
}

double caption_cap(const ResultFigureDef& def) { return 9.5 * def.scale; }

double distance_to(const std::vector<Vec2>& line, bool closed, Vec2 p) {
  double best = 1e300;
  const std::size_t n = line.size();
  if (n == 1) return (p - line[0]).norm();
  const std::size_t segs = closed && n > 2 ? n : n - 1;
  for (std::size_t i = 0; i < segs; ++i) {
    const Vec2 a = line[i], b = line[(i + 1) % n], ab = b - a;
    const double len2 = ab.dot(ab);
    const double u = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (p - (a + ab * u)).norm());
  }
  return best;
}

// The poles of `pts` inside `b` and not on the column's layout line.
std::vector<Vec2> shown(const std::vector<Vec2>& pts, const Box& b, const ResultColumn& col) {
  std::vector<Vec2> out;
  const bool hide = col.geometry_hide_m > 0 && !col.geometry.empty();
  for (const Vec2& p : pts)
    if (inside(b, p) && (!hide || distance_to(col.geometry, col.geometry_closed, p) >= col.geometry_hide_m))
      out.push_back(p);
  return out;
}

// The environment panel's legend entries (the glyphs as drawn below).
std::vector<LegendEntry> map_entries(const ResultFigureInput& in, const ResultFigureDef& def) {
  std::vector<LegendEntry> e = {
      {def.map_label, def.map_color, false, Marker::dot, 4.2},
      {def.target_label, def.target_color, false, Marker::circle, 9},
      {def.dummy1_label, def.dummy1_color, false, Marker::plus, 8},
      {def.dummy2_label, def.dummy2_color, false, Marker::cross, 8},
  };
  for (const ResultColumn& col : in.columns) {
    if (col.geometry.empty() || col.geometry_label.empty()) continue;
    bool seen = false;
    for (const LegendEntry& x : e) seen = seen || x.label == col.geometry_label;
    if (seen) continue;
    LegendEntry g{col.geometry_label, def.geometry_color, true};
    g.line_width_px = 1.4;
    e.push_back(g);
  }
  return e;
}

// Every method name once, in order of first appearance, with its colour, dash and band.
std::vector<LegendEntry> method_entries(const ResultFigureInput& in, const ResultFigureDef& def) {
  std::vector<LegendEntry> e;
  auto add = [&](const MethodSeries& ms) {
    for (LegendEntry& x : e)
      if (x.label == ms.name) {
        if (!ms.lo.empty() && !x.band) x.band = x.color.with_alpha(def.band_alpha * 1.5);
        return;
      }
    LegendEntry x{ms.name, ms.color.value_or(palette(static_cast<int>(e.size()))), true};
    x.dashed = ms.dashed;
    if (!ms.lo.empty()) x.band = x.color.with_alpha(def.band_alpha * 1.5);
    e.push_back(x);
  };
  for (const ResultColumn& col : in.columns) {
    for (const MethodSeries& ms : col.detected) add(ms);
    for (const MethodSeries& ms : col.localized) add(ms);
  }
  return e;
}

Color series_color(const MethodSeries& ms, const std::vector<LegendEntry>& methods) {
  if (ms.color) return *ms.color;
  for (const LegendEntry& x : methods)
    if (x.label == ms.name) return x.color;
  return palette(0);
}

struct Legends {
  LegendBlock maps, methods;
  std::vector<std::string> caption;
};

Legends legends(const ResultFigureInput& in, const ResultFigureDef& def) {
  Legends l;
  l.maps.heading = def.maps_heading;
  l.maps.entries = map_entries(in, def);
  l.methods.heading = def.methods_heading;
  l.methods.entries = method_entries(in, def);
  const int width = static_cast<int>(in.columns.size()) * def.column_width;
  if (!def.caption.empty())
    l.caption = wrap_text(def.caption, width - static_cast<int>(20 * def.scale), caption_cap(def));
  return l;
}

AxesStyle legend_style(const ResultFigureDef& def) {
  AxesStyle st;
  st.scale = def.scale;
  st.legend_font_px = 10.5;
  return st;
}

void draw_environment(Canvas& canvas, const PixelRect& plot, const ResultColumn& col, const ResultFigureDef& def) {
  const AxesStyle st = map_style(def);
  Box view = col.view;
  if (!(view.hi.x > view.lo.x) || !(view.hi.y > view.lo.y)) view = {{400, 400}, {600, 600}};
  const double s = def.scale;
  Axes axes(canvas, plot, view, true, st);
  axes.begin();
  const Box cull = axes.view().view().grown(1.0);
  // The layout line first, thin, so that every pole is drawn over it.
  if (col.geometry.size() >= 2) canvas.polyline(col.geometry, def.geometry_color, 1.4 * s, col.geometry_closed);
  const std::vector<Vec2> map = shown(col.map, cull, col), target = shown(col.target, cull, col),
                          d1 = shown(col.dummy1, cull, col), d2 = shown(col.dummy2, cull, col);
  canvas.markers(d1, Marker::plus, 7 * s, def.dummy1_color, 1.2 * s);
  canvas.markers(d2, Marker::cross, 7 * s, def.dummy2_color, 1.2 * s);
  canvas.fill_circles_px(map, 2.1 * s, def.map_color);
  canvas.circles_px(target, 4.0 * s, def.target_color, 1.2 * s);
  axes.finish();
}

void draw_curves(Canvas& canvas, const PixelRect& plot, const std::vector<MethodSeries>& series,
                 const std::string& y_label, const ResultFigureDef& def, const std::vector<LegendEntry>& methods) {
  const AxesStyle st = curve_style(def, y_label);
  std::size_t longest = 0;
  double vmax = 0;
  bool has_data = false;
  double band_max = 0;  // bands count for the range up to where the values allow
  for (const MethodSeries& ms : series) {
    longest = std::max(longest, ms.values.size());
    for (double v : ms.values)
      if (std::isfinite(v)) {
        vmax = has_data ? std::max(vmax, v) : v;
        has_data = true;
      }
    if (ms.hi.size() == ms.values.size())
      for (double v : ms.hi)
        if (std::isfinite(v)) band_max = std::max(band_max, v);
  }
  const double s = def.scale;
  std::vector<std::string> empty;
  std::vector<Color> colour;
  for (const MethodSeries& ms : series) {
    colour.push_back(series_color(ms, methods));
    if (std::none_of(ms.values.begin(), ms.values.end(), [](double v) { return std::isfinite(v); }))
      empty.push_back(ms.name);
  }
  const double xmax = longest > 1 ? static_cast<double>(longest - 1) : 100;
  double ytop = 100;
  if (def.y_max && *def.y_max > 0) {
    ytop = *def.y_max;
  } else if (has_data && vmax > 0) {
    const double t = nice_ceil(std::max(vmax, band_max) * 1.05);
    ytop = std::max(vmax <= 100 ? std::min(t, 100.0) : t, 1.0);
  }
  Axes axes(canvas, plot, {{0, 0}, {xmax, ytop}}, false, st);
  axes.begin();
  // Bands first, so that every line stays on top of every band; each band's edges are
  // drawn thin, so that overlapping bands stay apart.
  std::vector<Vec2> tris, edge_run;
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
    if (!tris.empty()) canvas.fill_triangles(tris, colour[i].with_alpha(def.band_alpha));
  }
  for (std::size_t i = 0; i < series.size(); ++i) {
    const MethodSeries& ms = series[i];
    if (ms.lo.size() != ms.values.size() || ms.hi.size() != ms.values.size()) continue;
    const Color edge = colour[i].with_alpha(std::min(1.0, 3 * def.band_alpha));
    for (const auto* bound : {&ms.lo, &ms.hi}) {
      edge_run.clear();
      for (std::size_t t = 0; t <= bound->size(); ++t) {
        if (t < bound->size() && std::isfinite((*bound)[t])) {
          edge_run.push_back({static_cast<double>(t), (*bound)[t]});
          continue;
        }
        if (edge_run.size() > 1) canvas.polyline(edge_run, edge, 0.9 * s);
        edge_run.clear();
      }
    }
  }
  std::vector<Vec2> run;
  for (std::size_t i = 0; i < series.size(); ++i) {
    const MethodSeries& ms = series[i];
    const Color c = colour[i];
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
  if (!has_data) {
    axes.message("no data");
  } else if (!empty.empty()) {
    std::string note = "no data:";
    for (std::size_t k = 0; k < empty.size(); ++k) note += (k ? ", " : " ") + empty[k];
    TextStyle ts;
    ts.height_px = 9 * s;
    ts.color = colors::dark_grey;
    ts.v = VAlign::top;
    canvas.text({static_cast<float>(plot.x + 5 * s), static_cast<float>(plot.y + 5 * s)}, note, ts);
  }
}

}  // namespace

PixelRect result_panel_plot(int column, int row, const ResultFigureDef& def) {
  const int x0 = column * def.column_width;
  const int top = header_height(def) + def.title_height;
  if (row <= 0) {
    const AxesMargins m = axes_margins(map_style(def));
    const int left = column_left(def);
    return {x0 + left, top + m.top, def.column_width - left - m.right, def.env_height - m.top - m.bottom};
  }
  const AxesMargins m = axes_margins(curve_style(def, "y"));
  const int y0 = top + def.env_height + (row >= 2 ? def.plot_height : 0);
  return {x0 + m.left, y0 + m.top, def.column_width - m.left - m.right, def.plot_height - m.top - m.bottom};
}

namespace {

int panels_bottom(const ResultFigureDef& def) {
  return header_height(def) + def.title_height + def.env_height + 2 * def.plot_height;
}

int footer_margin(const ResultFigureDef& def) { return static_cast<int>(std::lround(8 * def.scale)); }

int footer_height(const Legends& l, int figure_width, const ResultFigureDef& def) {
  const AxesStyle st = legend_style(def);
  const double s = def.scale;
  const int width = figure_width - 2 * footer_margin(def);
  int h = static_cast<int>(std::lround(6 * s)) + legend_block_height(l.maps, width, st) +
          static_cast<int>(std::lround(4 * s)) + legend_block_height(l.methods, width, st);
  if (!l.caption.empty()) h += static_cast<int>(std::ceil(6 * s + l.caption.size() * caption_cap(def) * 1.9));
  return h + static_cast<int>(std::lround(8 * s));
}

}  // namespace

PixelPoint result_figure_size(const ResultFigureInput& input, const ResultFigureDef& def) {
  const int columns = static_cast<int>(input.columns.size());
  const int width = std::max(columns, 0) * def.column_width;
  return {static_cast<float>(width),
          static_cast<float>(panels_bottom(def) + (columns > 0 ? footer_height(legends(input, def), width, def) : 0))};
}

void draw_result_figure(Canvas& canvas, const ResultFigureInput& input, const ResultFigureDef& def) {
  if (input.columns.empty()) throw RenderError("result figure: no column to draw");
  if (def.column_width < 120 || def.env_height < 100 || def.plot_height < 100 || def.title_height < 0)
    throw RenderError("result figure: panels too small (column_width >= 120, env_height and plot_height >= 100 px)");
  const PixelPoint size = result_figure_size(input, def);
  canvas.resize(static_cast<int>(size.x), static_cast<int>(size.y));
  canvas.begin(def.background);
  const Legends leg = legends(input, def);
  const double s = def.scale;
  if (!def.title.empty())
    draw_title_text(canvas, {size.x / 2, static_cast<float>(header_height(def) / 2.0 + 3 * s)}, def.title, 13 * s, s);
  for (std::size_t c = 0; c < input.columns.size(); ++c) {
    const ResultColumn& col = input.columns[c];
    if (!col.title.empty()) {
      const PixelRect top = result_panel_plot(static_cast<int>(c), 0, def);
      draw_title_text(canvas,
                      {static_cast<float>(top.x + top.w / 2.0),
                       static_cast<float>(header_height(def) + def.title_height / 2.0 + 4 * s)},
                      col.title, 15 * s, s);
    }
    const int ci = static_cast<int>(c);
    draw_environment(canvas, result_panel_plot(ci, 0, def), col, def);
    draw_curves(canvas, result_panel_plot(ci, 1, def), col.detected, def.detected_label, def, leg.methods.entries);
    draw_curves(canvas, result_panel_plot(ci, 2, def), col.localized, def.localized_label, def, leg.methods.entries);
  }
  // The legends and the caption, below the panels, across the whole width.
  const AxesStyle ls = legend_style(def);
  const int w = static_cast<int>(size.x);
  const int x = footer_margin(def);
  int y = panels_bottom(def) + static_cast<int>(std::lround(6 * s));
  draw_footer_rule(canvas, x, w - x, y - 3 * s, s);
  draw_legend_block(canvas, {x, y, w - 2 * x, 0}, leg.maps, ls);
  y += legend_block_height(leg.maps, w - 2 * x, ls) + static_cast<int>(std::lround(4 * s));
  draw_legend_block(canvas, {x, y, w - 2 * x, 0}, leg.methods, ls);
  y += legend_block_height(leg.methods, w - 2 * x, ls) + static_cast<int>(std::lround(6 * s));
  draw_caption_lines(canvas, x, y, leg.caption, caption_cap(def), s);
}

Image render_result_figure(const ResultFigureInput& input, const ResultFigureDef& def, Canvas* canvas) {
  if (input.columns.empty()) throw RenderError("result figure: no column to draw");
  std::unique_ptr<Canvas> own;
  if (!canvas) {
    const PixelPoint size = result_figure_size(input, def);
    CanvasDef cd;
    cd.width = std::max(1, static_cast<int>(size.x));
    cd.height = std::max(1, static_cast<int>(size.y));
    own = make_canvas(cd);
    canvas = own.get();
  }
  draw_result_figure(*canvas, input, def);
  return canvas->render();
}

}  // namespace amm
