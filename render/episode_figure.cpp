#include "render/episode_figure.h"

#include <algorithm>
#include <cmath>
#include <string>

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
    case EpisodeView::fixed:
      return def.fixed_view;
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
  l.style.title = "t=" + std::to_string(step);
  const AxesMargins m = axes_margins(l.style);
  const int avail_w = rect.w - m.left - m.right, avail_h = rect.h - m.top - m.bottom;
  const int side = std::max(10, std::min(avail_w, avail_h));
  l.plot = {rect.x + m.left + std::max(0, (avail_w - side) / 2), rect.y + m.top, side, side};
  l.box = frame_view(in, step, def);
  return l;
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

void draw_episode_frame(Canvas& canvas, const PixelRect& rect, const EpisodeHistory& in, int step,
                        const EpisodeFigureDef& def) {
  validate(in);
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
    canvas.segments(contour, def.ray_color.with_alpha(std::min(1.0, def.ray_color.a / 255.0 * 3)), std::max(0.8, 0.8 * k));
  }

  // Poles.
  std::vector<Vec2> pts;
  pts.reserve(in.poles.size());
  for (const Vec2& p : in.poles)
    if (inside(cull, p)) pts.push_back(p);
  canvas.fill_circles_px(pts, 1.7 * k, def.pole_color);

  // Trajectory up to this step.
  if (def.show_trajectory && step > 0) {
    std::vector<Vec2> path;
    path.reserve(t + 1);
    for (std::size_t i = 0; i <= t; ++i) path.push_back(in.poses[i].p);
    canvas.polyline(path, def.trajectory_color, 1.4 * k);
    canvas.fill_circles_px(path, 2.2 * k, def.trajectory_color);
  }

  // Detected so far.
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

  // The robot: a disc with a heading line.
  const PixelPoint rp = canvas.to_px(robot.p);
  const double hl = 17 * k;
  const PixelPoint hp{static_cast<float>(rp.x + hl * std::cos(robot.theta)),
                      static_cast<float>(rp.y - hl * std::sin(robot.theta))};
  canvas.line_px(rp, hp, def.robot_color, 2.4 * k);
  canvas.fill_circle_px(rp, 5.5 * k, def.robot_color);
  canvas.circle_px(rp, 5.5 * k, colors::white, 1.0 * k);

  // Hypotheses above the threshold, best first, on top of everything.
  if (t < in.hypotheses.size() && !in.hypotheses[t].empty()) {
    std::vector<ScoredPose> hs;
    for (const ScoredPose& h : in.hypotheses[t])
      if (h.score > def.hypothesis_min_score && finite(h.pose.p) && std::isfinite(h.pose.theta)) hs.push_back(h);
    std::stable_sort(hs.begin(), hs.end(), [](const ScoredPose& a, const ScoredPose& b) { return a.score > b.score; });
    if (static_cast<int>(hs.size()) > def.max_hypotheses) hs.resize(static_cast<std::size_t>(std::max(0, def.max_hypotheses)));
    const double len = def.hypothesis_length_px * k;
    std::vector<Vec2> seg, heads;
    for (const ScoredPose& h : hs) {
      const PixelPoint a = canvas.to_px(h.pose.p);
      const PixelPoint b{static_cast<float>(a.x + len * std::cos(h.pose.theta)),
                         static_cast<float>(a.y - len * std::sin(h.pose.theta))};
      seg.push_back(h.pose.p);
      seg.push_back(canvas.view().to_world(b));
      heads.push_back(h.pose.p);
    }
    canvas.segments(seg, def.hypothesis_color, 2.0 * k);
    canvas.fill_circles_px(heads, 2.2 * k, def.hypothesis_color);
  }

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
  return {static_cast<float>(cols * s), static_cast<float>(rows * s)};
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
  canvas.resize(cols * s, rows * s);
  canvas.begin(def.background);
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const int c = static_cast<int>(i) % cols, r = static_cast<int>(i) / cols;
    draw_episode_frame(canvas, {c * s, r * s, s, s}, input, steps[i], def);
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
