#include "render/episode_figure.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/text.h"
#include "render/axes.h"

namespace amm {

namespace {

void validate(const EpisodeHistory& in) {
  if (in.poses.empty()) throw RenderError("episode figure: the episode has no poses");
  const int n = static_cast<int>(in.poles.size());
  for (std::size_t t = 0; t < in.detected.size(); ++t)
    for (int id : in.detected[t])
      if (id < 0 || id >= n)
        throw RenderError("episode figure: step " + std::to_string(t) + " detects pole " + std::to_string(id) +
                          " but the environment has " + std::to_string(n) + " poles");
}

bool finite(Vec2 v) { return std::isfinite(v.x) && std::isfinite(v.y); }

Box frame_view(const EpisodeHistory& in, int step, const EpisodeFigureDef& def) {
  switch (def.view) {
    case EpisodeView::fixed: return def.fixed_view;
    case EpisodeView::fit: {
      Box b{{1e300, 1e300}, {-1e300, -1e300}};
      for (const Pose2& p : in.poses) {
        if (!finite(p.p)) continue;
        b.lo.x = std::min(b.lo.x, p.p.x);
        b.lo.y = std::min(b.lo.y, p.p.y);
        b.hi.x = std::max(b.hi.x, p.p.x);
        b.hi.y = std::max(b.hi.y, p.p.y);
      }
      if (b.lo.x > b.hi.x) b = {{-1, -1}, {1, 1}};
      return b.grown(std::max(def.fit_margin, 1.0));
    }
    case EpisodeView::follow:
    default: {
      const Vec2 c = in.poses[static_cast<std::size_t>(step)].p;
      const double h = def.half_width > 0 ? def.half_width : 40;
      return {{c.x - h, c.y - h}, {c.x + h, c.y + h}};
    }
  }
}

bool inside(const Box& b, Vec2 p) { return p.x >= b.lo.x && p.x <= b.hi.x && p.y >= b.lo.y && p.y <= b.hi.y; }

struct FrameLayout {
  double k = 1;  // sizes are given for 400 px frames
  AxesStyle style;
  PixelRect plot;
  Box box;
};

FrameLayout frame_layout(const PixelRect& rect, const EpisodeHistory& in, int step, const EpisodeFigureDef& def) {
  FrameLayout l;
  l.k = std::max(std::min(rect.w, rect.h), 50) / 400.0;
  l.style.scale = l.k;
  l.style.title = "t = " + std::to_string(step);
  l.style.x_label = "x [m]";
  l.style.y_label = "y [m]";
  const AxesMargins m = axes_margins(l.style);
  const int avail_w = rect.w - m.left - m.right, avail_h = rect.h - m.top - m.bottom;
  const int side = std::max(10, std::min(avail_w, avail_h));
  l.plot = {rect.x + m.left + std::max(0, (avail_w - side) / 2), rect.y + m.top, side, side};
  l.box = frame_view(in, step, def);
  return l;
}

// What a frame draws beyond the steps: the dummy-map poles in no place of the
// environment, and whether the estimated trajectory departs from the true one.
struct Extras {
  std::vector<Vec2> dummies;
  bool estimate = false;
};

Extras extras(const EpisodeHistory& in, const EpisodeFigureDef& def) {
  Extras e;
  std::vector<Vec2> poles = in.poles;
  std::sort(poles.begin(), poles.end(), [](Vec2 a, Vec2 b) { return a.x < b.x; });
  const double gap = std::max(def.dummy_pole_gap_m, 0.0);
  for (const Vec2& d : in.dummy_poles) {
    if (!finite(d)) continue;
    auto it = std::lower_bound(poles.begin(), poles.end(), d.x - gap, [](Vec2 p, double x) { return p.x < x; });
    bool near = false;
    for (; it != poles.end() && it->x <= d.x + gap && !near; ++it) near = (*it - d).norm() <= gap;
    if (!near) e.dummies.push_back(d);
  }
  const std::size_t n = std::min(in.estimated.size(), in.poses.size());
  for (std::size_t t = 0; t < n && !e.estimate; ++t)
    e.estimate = finite(in.estimated[t].p) && (in.estimated[t].p - in.poses[t].p).norm() > def.estimate_min_gap_m;
  return e;
}

// The score bin (0, 1, 2) of a hypothesis: three equal bins from the threshold to 1.
int score_bin(double score, double min_score) {
  const double lo = std::clamp(min_score, 0.0, 1.0), w = (1.0 - lo) / 3;
  if (!(w > 0)) return 2;
  return std::clamp(static_cast<int>((score - lo) / w), 0, 2);
}

// A dashed line through pixel points: `dash` px on, `gap` px off, continuing across
// vertices.
void dashed_px(Canvas& canvas, const std::vector<PixelPoint>& pts, double dash, double gap, Color c, double width) {
  double phase = 0;  // distance into the current on+off period
  const double period = dash + gap;
  std::vector<Vec2> pairs;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const double ax = pts[i - 1].x, ay = pts[i - 1].y, dx = pts[i].x - ax, dy = pts[i].y - ay;
    const double len = std::hypot(dx, dy);
    if (!(len > 0) || !std::isfinite(len)) continue;
    double u = 0;
    while (u < len) {
      const bool on = phase < dash;
      const double step = std::min(len - u, on ? dash - phase : period - phase);
      if (on) {
        const PixelPoint a{static_cast<float>(ax + dx * u / len), static_cast<float>(ay + dy * u / len)};
        const PixelPoint b{static_cast<float>(ax + dx * (u + step) / len),
                           static_cast<float>(ay + dy * (u + step) / len)};
        canvas.line_px(a, b, c, width);
      }
      u += step;
      phase = std::fmod(phase + step, period);
    }
  }
}

std::string score_label(int bin, double min_score) {
  const double lo = std::clamp(min_score, 0.0, 1.0), w = (1.0 - lo) / 3;
  return "pose hypothesis, score " + format_fixed(lo + bin * w, 2) + "-" + format_fixed(lo + (bin + 1) * w, 2);
}

AxesStyle footer_style(const EpisodeFigureDef& def) {
  AxesStyle st;
  st.scale = std::max(def.frame_size, 50) / 400.0;
  st.legend_font_px = 10.5;
  return st;
}

LegendBlock glyph_legend(const EpisodeHistory& in, const EpisodeFigureDef& def, const Extras& x) {
  LegendBlock b;
  b.column_width_px = 300;
  auto marker = [](const std::string& label, Color c, Marker m, double size) {
    LegendEntry e{label, c, false, m, size};
    return e;
  };
  b.entries.push_back(marker("pole, not detected yet", def.pole_color, Marker::dot, 3.6));
  LegendEntry det = marker("pole detected by step t", def.pole_color, Marker::dot, 3.6);
  det.overlay = Marker::circle;
  det.overlay_color = def.detected_color;
  det.overlay_size_px = 10.6;
  b.entries.push_back(det);
  if (!x.dummies.empty())
    b.entries.push_back(marker("dummy-map pole (no pole there)", def.dummy_color, Marker::plus, 6));
  if (def.show_trajectory) {
    LegendEntry t{"true trajectory, steps 0..t", def.trajectory_color, true, Marker::dot, 4.4};
    t.line_width_px = 1.4;
    t.marker_on_line = t.marker_repeat = true;
    t.new_row = true;
    b.entries.push_back(t);
    if (x.estimate) {
      LegendEntry e{"robot's own pose estimate (drifts)", def.estimate_color, true, Marker::dot, 3.8};
      e.dashed = true;
      e.line_width_px = 1.6;
      e.marker_on_line = e.marker_repeat = true;
      b.entries.push_back(e);
    }
  }
  LegendEntry robot{"robot at step t and its heading", def.robot_color, true, Marker::dot, 11};
  robot.new_row = !def.show_trajectory;  // the paths and the robot: one row
  robot.line_width_px = 2.4;
  robot.marker_on_line = true;
  b.entries.push_back(robot);
  if (def.show_rays) {
    LegendEntry r = marker("area the rays of step t swept", def.ray_color.with_alpha(0.6), Marker::dot, 10);
    b.entries.push_back(r);
  }
  bool any_hypothesis = false;
  for (const auto& h : in.hypotheses) any_hypothesis = any_hypothesis || !h.empty();
  if (any_hypothesis)
    for (int k = 0; k < 3; ++k) {
      b.entries.push_back(
          marker(score_label(k, def.hypothesis_min_score), def.hypothesis_colors[k], Marker::circle, 13));
      b.entries.back().new_row = k == 0;  // the score bins in a row of their own
    }
  return b;
}

double caption_cap(const EpisodeFigureDef& def) { return 9.5 * std::max(def.frame_size, 50) / 400.0; }

int footer_height(const EpisodeHistory& in, const EpisodeFigureDef& def, int width, const Extras& x,
                  std::vector<std::string>* caption = nullptr) {
  if (!def.legend) return 0;
  const AxesStyle st = footer_style(def);
  const double s = st.scale;
  const int margin = static_cast<int>(std::lround(8 * s));
  int h = static_cast<int>(std::lround(6 * s)) + legend_block_height(glyph_legend(in, def, x), width - 2 * margin, st);
  std::vector<std::string> lines;
  if (!def.caption.empty())
    lines = wrap_text(def.caption, width - 2 * margin - static_cast<int>(10 * s), caption_cap(def));
  if (!lines.empty()) h += static_cast<int>(std::ceil(4 * s + lines.size() * caption_cap(def) * 1.9));
  if (caption) *caption = lines;
  return h + margin;
}

}  // namespace

ViewTransform episode_frame_view(const PixelRect& rect, const EpisodeHistory& input, int step,
                                 const EpisodeFigureDef& def) {
  if (step < 0 || step >= static_cast<int>(input.poses.size()))
    throw RenderError("episode figure: step " + std::to_string(step) + " is outside the episode");
  const FrameLayout l = frame_layout(rect, input, step, def);
  return ViewTransform(l.box, l.plot, true);
}

std::vector<int> episode_figure_steps(const EpisodeHistory& input, const EpisodeFigureDef& def) {
  std::vector<int> out;
  const int last = static_cast<int>(input.poses.size()) - 1;
  for (int s : def.steps)
    if (s >= 0 && s <= last) out.push_back(s);
  return out;
}

namespace {
void draw_frame(Canvas& canvas, const PixelRect& rect, const EpisodeHistory& in, int step, const EpisodeFigureDef& def,
                const Extras& extra);
}  // namespace

void draw_episode_frame(Canvas& canvas, const PixelRect& rect, const EpisodeHistory& in, int step,
                        const EpisodeFigureDef& def) {
  validate(in);
  draw_frame(canvas, rect, in, step, def, extras(in, def));
}

namespace {
void draw_frame(Canvas& canvas, const PixelRect& rect, const EpisodeHistory& in, int step, const EpisodeFigureDef& def,
                const Extras& extra) {
  if (step < 0 || step >= static_cast<int>(in.poses.size()))
    throw RenderError("episode figure: step " + std::to_string(step) + " is outside the episode (0.." +
                      std::to_string(in.poses.size() - 1) + ")");
  const FrameLayout lay = frame_layout(rect, in, step, def);
  const double k = lay.k;
  const AxesStyle& st = lay.style;
  const PixelRect& plot = lay.plot;
  Axes axes(canvas, plot, lay.box, true, st);
  axes.begin();
  const Box view = axes.view().view();
  const Box cull = view.grown(2.0);
  const std::size_t t = static_cast<std::size_t>(step);
  const Pose2 robot = in.poses[t];

  // Rays of this step: the area they swept, as a fan of triangles between neighbouring
  // rays (no overlap, so the shade is even), outlined by the scan's contour.
  if (def.show_rays && t < in.rays.size() && !in.rays[t].empty()) {
    const std::vector<Vec2>& ends = in.rays[t];
    std::vector<Vec2> fan, contour;
    fan.reserve(ends.size() * 3);
    contour.reserve(ends.size() * 2);
    const std::size_t n = ends.size();
    for (std::size_t i = 0; i < n && n >= 2; ++i) {
      const Vec2 a = ends[i], b = ends[(i + 1) % n];
      if (!finite(a) || !finite(b) || (i + 1 == n && n < 3)) continue;
      // Only neighbours less than 15 degrees apart (a partial scan does not close).
      const Vec2 da = a - robot.p, db = b - robot.p;
      const double ang = std::atan2(da.x * db.y - da.y * db.x, da.dot(db));
      if (std::fabs(ang) > deg2rad(15)) continue;
      fan.insert(fan.end(), {robot.p, a, b});
      contour.insert(contour.end(), {a, b});
    }
    canvas.fill_triangles(fan, def.ray_color);
    canvas.segments(contour, def.ray_color.with_alpha(std::min(1.0, def.ray_color.a / 255.0 * 3)),
                    std::max(0.8, 0.8 * k));
  }

  // Poles.
  std::vector<Vec2> pts;
  pts.reserve(in.poles.size());
  for (const Vec2& p : in.poles)
    if (inside(cull, p)) pts.push_back(p);
  canvas.fill_circles_px(pts, 1.7 * k, def.pole_color);
  pts.clear();
  for (const Vec2& p : extra.dummies)
    if (inside(cull, p)) pts.push_back(p);
  canvas.markers(pts, Marker::plus, 6 * k, def.dummy_color, 1.1 * k);

  // Detected so far (under the trajectories, which stay visible over dense poles).
  std::vector<std::uint8_t> seen(in.poles.size(), 0);
  int detected = 0;
  for (std::size_t i = 0; i <= t && i < in.detected.size(); ++i)
    for (int id : in.detected[i]) {
      std::uint8_t& s = seen[static_cast<std::size_t>(id)];
      if (!s) ++detected;
      s = 1;
    }
  pts.clear();
  for (std::size_t i = 0; i < seen.size(); ++i)
    if (seen[i] && inside(cull, in.poles[i])) pts.push_back(in.poles[i]);
  canvas.circles_px(pts, 4.6 * k, def.detected_color, 1.4 * k);

  // Trajectories up to this step: the true one, then the robot's own estimate (dashed).
  if (def.show_trajectory && step > 0) {
    std::vector<Vec2> path;
    path.reserve(t + 1);
    for (std::size_t i = 0; i <= t; ++i) path.push_back(in.poses[i].p);
    canvas.polyline(path, def.trajectory_color, 1.4 * k);
    canvas.fill_circles_px(path, 2.2 * k, def.trajectory_color);
    if (extra.estimate) {
      std::vector<PixelPoint> est;
      for (std::size_t i = 0; i <= t && i < in.estimated.size(); ++i)
        if (finite(in.estimated[i].p)) est.push_back(canvas.to_px(in.estimated[i].p));
      dashed_px(canvas, est, 5 * k, 3.5 * k, def.estimate_color, 1.6 * k);
      for (const PixelPoint& p : est) canvas.fill_circle_px(p, 1.9 * k, def.estimate_color);
    }
  }

  // Hypotheses above the threshold, lowest score first (the best on top of the others):
  // a ring at the position, larger than the robot's disc, and a tick along the heading
  // from the ring outwards; under the robot, whose heading line stays visible.
  if (t < in.hypotheses.size() && !in.hypotheses[t].empty()) {
    std::vector<ScoredPose> hs;
    for (const ScoredPose& h : in.hypotheses[t])
      if (h.score > def.hypothesis_min_score && finite(h.pose.p) && std::isfinite(h.pose.theta)) hs.push_back(h);
    std::stable_sort(hs.begin(), hs.end(), [](const ScoredPose& a, const ScoredPose& b) { return a.score > b.score; });
    if (static_cast<int>(hs.size()) > def.max_hypotheses)
      hs.resize(static_cast<std::size_t>(std::max(0, def.max_hypotheses)));
    const double ring = 7.5 * k, len = def.hypothesis_length_px * k;
    for (int bin = 0; bin < 3; ++bin) {
      std::vector<Vec2> at, seg;
      for (auto it = hs.rbegin(); it != hs.rend(); ++it) {
        if (score_bin(it->score, def.hypothesis_min_score) != bin) continue;
        const PixelPoint a = canvas.to_px(it->pose.p);
        const double c = std::cos(it->pose.theta), sn = std::sin(it->pose.theta);
        at.push_back(it->pose.p);
        seg.push_back(
            canvas.view().to_world({static_cast<float>(a.x + ring * c), static_cast<float>(a.y - ring * sn)}));
        seg.push_back(canvas.view().to_world(
            {static_cast<float>(a.x + (ring + len) * c), static_cast<float>(a.y - (ring + len) * sn)}));
      }
      const Color col = def.hypothesis_colors[bin];
      canvas.circles_px(at, ring, col, 1.8 * k);
      canvas.segments(seg, col, 2.0 * k);
    }
  }

  // The robot on top: a disc with a heading line.
  const PixelPoint rp = canvas.to_px(robot.p);
  const double hl = 17 * k;
  const PixelPoint hp{static_cast<float>(rp.x + hl * std::cos(robot.theta)),
                      static_cast<float>(rp.y - hl * std::sin(robot.theta))};
  canvas.line_px(rp, hp, def.robot_color, 2.4 * k);
  canvas.fill_circle_px(rp, 5.5 * k, def.robot_color);
  canvas.circle_px(rp, 5.5 * k, colors::white, 1.0 * k);

  axes.finish();

  if (def.show_counts) {
    TextStyle ts;
    ts.height_px = 9.5 * k;
    ts.color = colors::dark_grey;
    ts.v = VAlign::top;
    const std::string s = "detected " + std::to_string(detected) + "/" + std::to_string(in.poles.size());
    const PixelPoint sz = canvas.text_size(s, ts);
    const PixelRect bg{plot.x + 1, plot.y + 1, static_cast<int>(sz.x + 8 * k), static_cast<int>(sz.y + 7 * k)};
    canvas.fill_rect_px(bg, colors::white.with_alpha(0.8));
    canvas.text({static_cast<float>(bg.x + 4 * k), static_cast<float>(bg.y + 3.5 * k)}, s, ts);
  }
}

}  // namespace

Image render_episode_frame(Canvas& canvas, const EpisodeHistory& input, int step, const EpisodeFigureDef& def) {
  const int s = std::max(def.frame_size, 50);
  canvas.resize(s, s);
  canvas.begin(def.background);
  draw_episode_frame(canvas, {0, 0, s, s}, input, step, def);
  return canvas.render();
}

PixelPoint episode_figure_size(const EpisodeHistory& input, const EpisodeFigureDef& def) {
  const int frames = static_cast<int>(episode_figure_steps(input, def).size());
  const int s = std::max(def.frame_size, 50);
  const int cols = std::max(1, std::min(def.columns, frames));
  const int rows = std::max(1, (frames + cols - 1) / cols);
  const int footer = input.poses.empty() ? 0 : footer_height(input, def, cols * s, extras(input, def));
  return {static_cast<float>(cols * s), static_cast<float>(rows * s + footer)};
}

void draw_episode_figure(Canvas& canvas, const EpisodeHistory& input, const EpisodeFigureDef& def) {
  validate(input);
  const std::vector<int> steps = episode_figure_steps(input, def);
  if (steps.empty())
    throw RenderError("episode figure: none of the requested steps lies in the episode (steps 0.." +
                      std::to_string(input.poses.size() - 1) + ")");
  const int s = std::max(def.frame_size, 50);
  const int cols = std::max(1, std::min(def.columns, static_cast<int>(steps.size())));
  const int rows = (static_cast<int>(steps.size()) + cols - 1) / cols;
  const Extras extra = extras(input, def);
  std::vector<std::string> caption;
  const int footer = footer_height(input, def, cols * s, extra, &caption);
  canvas.resize(cols * s, rows * s + footer);
  canvas.begin(def.background);
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const int c = static_cast<int>(i) % cols, r = static_cast<int>(i) / cols;
    draw_frame(canvas, {c * s, r * s, s, s}, input, steps[i], def, extra);
  }
  if (!def.legend) return;
  // One legend for all frames, and the caption, below the grid.
  const AxesStyle st = footer_style(def);
  const double k = st.scale;
  const int w = cols * s, margin = static_cast<int>(std::lround(8 * k));
  int y = rows * s + static_cast<int>(std::lround(6 * k));
  canvas.line_px({static_cast<float>(margin), static_cast<float>(y - 3 * k)},
                 {static_cast<float>(w - margin), static_cast<float>(y - 3 * k)}, colors::light_grey, std::max(1.0, k));
  const LegendBlock legend = glyph_legend(input, def, extra);
  draw_legend_block(canvas, {margin, y, w - 2 * margin, 0}, legend, st);
  y += legend_block_height(legend, w - 2 * margin, st) + static_cast<int>(std::lround(4 * k));
  TextStyle cs;
  cs.height_px = caption_cap(def);
  cs.color = colors::dark_grey;
  cs.v = VAlign::middle;
  for (const std::string& line : caption) {
    canvas.text({static_cast<float>(margin + 5 * k), static_cast<float>(y + caption_cap(def) * 0.95)}, line, cs);
    y += static_cast<int>(std::lround(caption_cap(def) * 1.9));
  }
}

Image render_episode_figure(const EpisodeHistory& input, const EpisodeFigureDef& def, Canvas* canvas) {
  validate(input);
  std::unique_ptr<Canvas> own;
  if (!canvas) {
    const PixelPoint size = episode_figure_size(input, def);
    CanvasDef cd;
    cd.width = static_cast<int>(size.x);
    cd.height = static_cast<int>(size.y);
    own = make_canvas(cd);
    canvas = own.get();
  }
  draw_episode_figure(*canvas, input, def);
  return canvas->render();
}

}  // namespace amm
