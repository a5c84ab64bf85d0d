#include "render/axes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/text.h"

namespace amm {

namespace {

// Ticks (multiples of step) inside [lo, hi].
int tick_count(double lo, double hi, double step) {
  return static_cast<int>(std::floor(hi / step + 1e-9) - std::ceil(lo / step - 1e-9)) + 1;
}

float snap(double v) { return static_cast<float>(std::floor(v) + 0.5); }

}  // namespace

double nice_step(double lo, double hi, int max_ticks) {
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return 1;
  max_ticks = std::max(max_ticks, 2);
  const double span = hi - lo;
  double base = std::pow(10.0, std::floor(std::log10(span / max_ticks)) - 1);
  static constexpr double kMant[] = {1, 2, 2.5, 5};
  for (int guard = 0; guard < 40; ++guard, base *= 10) {
    for (double m : kMant) {
      const double step = m * base;
      if (tick_count(lo, hi, step) <= max_ticks) return step;
    }
  }
  return span;
}

std::vector<double> nice_ticks(double lo, double hi, int max_ticks) {
  std::vector<double> out;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return out;
  const double step = nice_step(lo, hi, max_ticks);
  const double first = std::ceil(lo / step - 1e-9);
  const int n = tick_count(lo, hi, step);
  for (int i = 0; i < n; ++i) {
    double v = (first + i) * step;
    if (std::fabs(v) < step * 1e-9) v = 0;
    out.push_back(v);
  }
  return out;
}

double nice_ceil(double v) {
  if (!(v > 0) || !std::isfinite(v)) return 0;
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  static constexpr double kMant[] = {1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6, 8, 9, 10};
  for (double m : kMant)
    if (m * p >= v * (1 - 1e-12)) return m * p;
  return 10 * p;
}

std::string format_tick(double v, double step) {
  int decimals = 0;
  for (double s = std::fabs(step); decimals < 6; ++decimals, s *= 10)
    if (std::fabs(s - std::round(s)) < 1e-6 * std::max(1.0, s)) break;
  return format_fixed(v, decimals);  // any magnitude, no "-0"
}

AxesMargins axes_margins(const AxesStyle& st) {
  const double s = st.scale, f = st.font_px * s;
  AxesMargins m;
  // Tick labels of up to four digits (Hershey digits are about 0.9 cap heights wide).
  const double tick = 4 * s + 4 * s;
  m.left = static_cast<int>(std::ceil(tick + 4 * 0.9 * f + 6 * s));
  if (!st.y_label.empty()) m.left += static_cast<int>(std::ceil(1.1 * f * 1.45 + 6 * s));
  m.bottom = static_cast<int>(std::ceil(tick + f * 1.3 + 6 * s));
  if (!st.x_label.empty()) m.bottom += static_cast<int>(std::ceil(1.1 * f * 1.45 + 4 * s));
  m.top = static_cast<int>(std::ceil(st.title.empty() ? 10 * s : 1.35 * f + 14 * s));
  // Half of a four-digit tick label under the right edge.
  m.right = static_cast<int>(std::ceil(2 * 0.9 * f + 4 * s));
  return m;
}

Axes::Axes(Canvas& canvas, const PixelRect& plot, const Box& data, bool equal_aspect, const AxesStyle& style)
    : canvas_(canvas), plot_(plot), view_(data, plot, equal_aspect), style_(style) {
  const Box& v = view_.view();
  // About one tick per 45 px at most, and never more than asked.
  const int mx = std::max(2, std::min(plot.w / static_cast<int>(std::max(1.0, 45 * style.scale)), style.max_x_ticks));
  const int my = std::max(2, std::min(plot.h / static_cast<int>(std::max(1.0, 30 * style.scale)), style.max_y_ticks));
  xstep_ = nice_step(v.lo.x, v.hi.x, mx);
  ystep_ = nice_step(v.lo.y, v.hi.y, my);
  xt_ = nice_ticks(v.lo.x, v.hi.x, mx);
  if (!style.x_ticks.empty()) {
    if (style.x_ticks.size() != style.x_tick_labels.size())
      throw RenderError("axes: " + std::to_string(style.x_ticks.size()) + " x ticks, " +
                        std::to_string(style.x_tick_labels.size()) + " labels");
    xt_ = style.x_ticks;
  }
  yt_ = nice_ticks(v.lo.y, v.hi.y, my);
}

void Axes::begin() {
  canvas_.set_clip(std::nullopt);
  if (style_.background.a > 0) canvas_.fill_rect_px(plot_, style_.background);
  if (style_.grid) {
    const double w = std::max(1.0, std::round(style_.scale));
    for (double x : xt_) {
      const float px = snap(view_.to_px({x, 0}).x);
      if (px > plot_.x + 1 && px < plot_.right() - 1)
        canvas_.line_px({px, float(plot_.y)}, {px, float(plot_.bottom())}, style_.grid_color, w);
    }
    for (double y : yt_) {
      const float py = snap(view_.to_px({0, y}).y);
      if (py > plot_.y + 1 && py < plot_.bottom() - 1)
        canvas_.line_px({float(plot_.x), py}, {float(plot_.right()), py}, style_.grid_color, w);
    }
  }
  canvas_.set_view(view_);
  canvas_.set_clip(plot_);
}

void Axes::finish() {
  canvas_.set_clip(std::nullopt);
  const double s = style_.scale;
  const int fw = std::max(1, static_cast<int>(std::lround(s)));
  const Color fc = style_.frame_color;
  canvas_.rect_px({plot_.x - fw, plot_.y - fw, plot_.w + 2 * fw, plot_.h + 2 * fw}, fc, fw);
  const double tick = 4 * s;
  TextStyle ts;
  ts.height_px = style_.font_px * s;
  ts.color = fc;
  // x ticks below the frame
  ts.h = HAlign::center;
  ts.v = VAlign::top;
  for (std::size_t i = 0; i < xt_.size(); ++i) {
    const float px = snap(view_.to_px({xt_[i], 0}).x);
    const float y0 = static_cast<float>(plot_.bottom() + fw);
    canvas_.line_px({px, y0}, {px, static_cast<float>(y0 + tick)}, fc, fw);
    const std::string label = style_.x_ticks.empty() ? format_tick(xt_[i], xstep_) : style_.x_tick_labels[i];
    canvas_.text({px, static_cast<float>(y0 + tick + 4 * s)}, label, ts);
  }
  // y ticks left of the frame
  ts.h = HAlign::right;
  ts.v = VAlign::middle;
  for (double y : yt_) {
    const float py = snap(view_.to_px({0, y}).y);
    const float x0 = static_cast<float>(plot_.x - fw);
    canvas_.line_px({x0, py}, {static_cast<float>(x0 - tick), py}, fc, fw);
    canvas_.text({static_cast<float>(x0 - tick - 3 * s), py}, format_tick(y, ystep_), ts);
  }
  TextStyle ls = ts;
  ls.height_px = style_.font_px * s * 1.1;
  if (!style_.x_label.empty()) {
    ls.h = HAlign::center;
    ls.v = VAlign::top;
    canvas_.text({static_cast<float>(plot_.x + plot_.w / 2.0),
                  static_cast<float>(plot_.bottom() + fw + tick + 4 * s + ts.height_px * 1.3 + 6 * s)},
                 style_.x_label, ls);
  }
  if (!style_.y_label.empty()) {
    const AxesMargins m = axes_margins(style_);
    ls.vertical = true;
    ls.h = HAlign::left;
    ls.v = VAlign::middle;
    canvas_.text({static_cast<float>(plot_.x - m.left + 2 * s), static_cast<float>(plot_.y + plot_.h / 2.0)},
                 style_.y_label, ls);
  }
  if (!style_.title.empty()) {
    TextStyle tt = ts;
    tt.height_px = style_.font_px * s * 1.35;
    tt.h = HAlign::center;
    tt.v = VAlign::baseline;
    canvas_.text({static_cast<float>(plot_.x + plot_.w / 2.0), static_cast<float>(plot_.y - fw - 8 * s)}, style_.title,
                 tt);
  }
}

namespace {
struct LegendMetrics {
  double pad, sample, gap, row, inset;
};
LegendMetrics legend_metrics(const AxesStyle& st) {
  const double s = st.scale, f = st.legend_font_px * s;
  return {5 * s, 22 * s, 5 * s, f * 1.85, 6 * s};
}

// The sample of an entry, `sample` px wide, starting at x0 on the row's centre line cy.
void draw_sample(Canvas& canvas, const LegendEntry& e, float x0, float cy, double sample, double s) {
  if (e.line) {
    if (e.band) {
      const int bh = static_cast<int>(std::lround(9 * s));
      canvas.fill_rect_px({static_cast<int>(x0), static_cast<int>(std::lround(cy - bh / 2.0)),
                           static_cast<int>(std::lround(sample)), bh},
                          *e.band);
    }
    const double w = e.line_width_px * s;
    if (!e.dashed) {
      canvas.line_px({x0, cy}, {static_cast<float>(x0 + sample), cy}, e.color, w);
    } else {
      const double dash = sample / 4.6;  // on, off, on, off, on: three dashes
      for (int k = 0; k < 3; ++k) {
        const double a = x0 + k * 1.8 * dash;
        canvas.line_px({static_cast<float>(a), cy}, {static_cast<float>(a + dash), cy}, e.color, w);
      }
    }
    if (e.marker_on_line) {
      const float inset = static_cast<float>(e.marker_repeat ? 3 * s : 5 * s);
      canvas.marker_px({x0 + inset, cy}, e.marker, e.marker_size_px * s, e.color, 1.5 * s);
      if (e.marker_repeat)
        canvas.marker_px({static_cast<float>(x0 + sample - inset), cy}, e.marker, e.marker_size_px * s, e.color,
                         1.5 * s);
    }
    return;
  }
  const PixelPoint c{static_cast<float>(x0 + sample / 2), cy};
  canvas.marker_px(c, e.marker, e.marker_size_px * s, e.color, 1.5 * s);
  if (e.overlay) canvas.marker_px(c, *e.overlay, e.overlay_size_px * s, e.overlay_color, 1.4 * s);
}

double block_row(const AxesStyle& st) { return st.legend_font_px * st.scale * 2.0; }
double block_heading(const AxesStyle& st) { return st.legend_font_px * st.scale * 2.3; }
// A column's width (px): the block's, or wider when an entry's label would not fit in it
// (its width estimated as wrap_text() does, 0.9 cap heights a character, so the block has
// the same size on every back-end).
double block_column_width(const LegendBlock& b, const AxesStyle& st) {
  const LegendMetrics lm = legend_metrics(st);
  double widest = b.column_width_px * st.scale;
  for (const LegendEntry& e : b.entries)
    widest = std::max(
        widest, lm.pad + lm.sample + lm.gap + 0.9 * st.legend_font_px * st.scale * static_cast<double>(e.label.size()));
  return widest;
}
int block_columns(const LegendBlock& b, int width, const AxesStyle& st) {
  return std::max(1, static_cast<int>(width / std::max(1.0, block_column_width(b, st))));
}

// The (row, column) of each entry.
std::vector<std::pair<int, int>> block_cells(const LegendBlock& b, int cols) {
  std::vector<std::pair<int, int>> cells;
  int r = 0, c = 0;
  for (std::size_t i = 0; i < b.entries.size(); ++i) {
    if (i > 0 && (c == cols || (b.entries[i].new_row && c > 0))) {
      ++r;
      c = 0;
    }
    cells.push_back({r, c++});
  }
  return cells;
}
}  // namespace

int legend_block_height(const LegendBlock& b, int width, const AxesStyle& st) {
  if (b.entries.empty()) return 0;
  const int cols = block_columns(b, width, st);
  const int rows = block_cells(b, cols).back().first + 1;
  return static_cast<int>(std::ceil((b.heading.empty() ? 0 : block_heading(st)) + rows * block_row(st) + 4 * st.scale));
}

void draw_legend_block(Canvas& canvas, const PixelRect& rect, const LegendBlock& b, const AxesStyle& st) {
  if (b.entries.empty()) return;
  const double s = st.scale;
  const LegendMetrics lm = legend_metrics(st);
  double y = rect.y;
  if (!b.heading.empty()) {
    TextStyle hs;
    hs.height_px = st.legend_font_px * s * 1.05;
    hs.thickness = std::max(1, static_cast<int>(std::lround(2 * s)));
    hs.v = VAlign::middle;
    canvas.text({static_cast<float>(rect.x + lm.pad), static_cast<float>(y + block_heading(st) / 2)}, b.heading, hs);
    y += block_heading(st);
  }
  const int cols = block_columns(b, rect.w, st);
  const double cw = block_column_width(b, st);
  TextStyle ts;
  ts.height_px = st.legend_font_px * s;
  ts.v = VAlign::middle;
  const std::vector<std::pair<int, int>> cells = block_cells(b, cols);
  for (std::size_t i = 0; i < b.entries.size(); ++i) {
    const auto [r, c] = cells[i];
    const float x0 = static_cast<float>(rect.x + lm.pad + c * cw);
    const float cy = static_cast<float>(y + block_row(st) * (r + 0.5));
    draw_sample(canvas, b.entries[i], x0, cy, lm.sample, s);
    canvas.text({static_cast<float>(x0 + lm.sample + lm.gap), cy}, b.entries[i].label, ts);
  }
}

void draw_title_text(Canvas& canvas, PixelPoint centre, const std::string& text, double cap_px, double scale) {
  TextStyle ts;
  ts.height_px = cap_px;
  ts.thickness = std::max(1, static_cast<int>(std::lround(2 * scale)));
  ts.h = HAlign::center;
  ts.v = VAlign::middle;
  canvas.text(centre, text, ts);
}

void draw_footer_rule(Canvas& canvas, int x0, int x1, double y, double scale) {
  canvas.line_px({static_cast<float>(x0), static_cast<float>(y)}, {static_cast<float>(x1), static_cast<float>(y)},
                 colors::light_grey, std::max(1.0, scale));
}

int draw_caption_lines(Canvas& canvas, int x, int y, const std::vector<std::string>& lines, double cap_px,
                       double scale) {
  TextStyle cs;
  cs.height_px = cap_px;
  cs.color = colors::dark_grey;
  cs.v = VAlign::middle;
  for (const std::string& line : lines) {
    canvas.text({static_cast<float>(x + 5 * scale), static_cast<float>(y + cap_px * 0.95)}, line, cs);
    y += static_cast<int>(std::lround(cap_px * 1.9));
  }
  return y;
}

std::vector<std::string> wrap_text(const std::string& text, int width, double cap_px) {
  // Both fonts stay under 0.9 cap heights per character on average for prose.
  const std::size_t per_line = static_cast<std::size_t>(std::max(10.0, width / (0.9 * std::max(cap_px, 1.0))));
  std::vector<std::string> lines;
  std::string line;
  std::size_t i = 0;
  while (i < text.size()) {
    std::size_t j = text.find(' ', i);
    if (j == std::string::npos) j = text.size();
    const std::string word = text.substr(i, j - i);
    if (!line.empty() && line.size() + 1 + word.size() > per_line) {
      lines.push_back(line);
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
    i = j + 1;
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

PixelPoint Axes::legend_size(std::span<const LegendEntry> entries) const {
  const LegendMetrics lm = legend_metrics(style_);
  TextStyle ts;
  ts.height_px = style_.legend_font_px * style_.scale;
  double tw = 0;
  for (const LegendEntry& e : entries) tw = std::max(tw, static_cast<double>(canvas_.text_size(e.label, ts).x));
  return {static_cast<float>(std::ceil(2 * lm.pad + lm.sample + lm.gap + tw)),
          static_cast<float>(std::ceil(2 * lm.pad + lm.row * (static_cast<double>(entries.size()) - 0.25)))};
}

PixelRect Axes::legend_box(Corner c, PixelPoint size) const {
  const int inset = static_cast<int>(legend_metrics(style_).inset);
  const int bw = static_cast<int>(size.x), bh = static_cast<int>(size.y);
  const bool left = c == Corner::top_left || c == Corner::bottom_left;
  const bool top = c == Corner::top_left || c == Corner::top_right;
  return {left ? plot_.x + inset : plot_.right() - inset - bw, top ? plot_.y + inset : plot_.bottom() - inset - bh, bw,
          bh};
}

std::pair<Corner, std::size_t> Axes::legend_corner(std::span<const LegendEntry> entries,
                                                   std::span<const Vec2> avoid) const {
  const PixelPoint size = legend_size(entries);
  std::pair<Corner, std::size_t> best{Corner::top_left, static_cast<std::size_t>(-1)};
  for (Corner c : {Corner::top_left, Corner::top_right, Corner::bottom_right, Corner::bottom_left}) {
    const PixelRect r = legend_box(c, size);
    const PixelRect grown{r.x - 3, r.y - 3, r.w + 6, r.h + 6};
    std::size_t n = 0;
    for (const Vec2& p : avoid) n += grown.contains(view_.to_px(p)) ? 1 : 0;
    if (n < best.second) best = {c, n};
  }
  return best;
}

void Axes::legend(std::span<const LegendEntry> entries, std::optional<Corner> corner, std::span<const Vec2> avoid) {
  if (entries.empty()) return;
  const double s = style_.scale;
  const LegendMetrics lm = legend_metrics(style_);
  TextStyle ts;
  ts.height_px = style_.legend_font_px * s;
  ts.v = VAlign::middle;
  const Corner chosen = corner ? *corner : legend_corner(entries, avoid).first;
  const PixelRect box = legend_box(chosen, legend_size(entries));
  canvas_.set_clip(std::nullopt);
  canvas_.fill_rect_px(box, colors::white.with_alpha(0.88));
  canvas_.rect_px(box, {200, 200, 200}, std::max(1.0, std::round(s)));
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const LegendEntry& e = entries[i];
    const float cy = static_cast<float>(box.y + lm.pad + lm.row * (static_cast<double>(i) + 0.5) - lm.row * 0.125);
    const float x0 = static_cast<float>(box.x + lm.pad);
    draw_sample(canvas_, e, x0, cy, lm.sample, s);
    canvas_.text({static_cast<float>(x0 + lm.sample + lm.gap), cy}, e.label, ts);
  }
}

void Axes::message(const std::string& text) {
  TextStyle ts;
  ts.height_px = style_.font_px * style_.scale * 1.3;
  ts.color = colors::grey;
  ts.h = HAlign::center;
  ts.v = VAlign::middle;
  canvas_.text({static_cast<float>(plot_.x + plot_.w / 2.0), static_cast<float>(plot_.y + plot_.h / 2.0)}, text, ts);
}

}  // namespace amm
