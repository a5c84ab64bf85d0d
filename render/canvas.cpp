#include "render/canvas.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "render/image.h"

namespace amm {

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTwoPi = 2.0 * M_PI;

// Enough segments that a chord is at most ~2.5 px long.
int circle_segments(double r_px) { return std::clamp(static_cast<int>(std::ceil(kTwoPi * r_px / 2.5)), 10, 128); }

PixelPoint pp(double x, double y) { return {static_cast<float>(x), static_cast<float>(y)}; }

bool finite(PixelPoint p) { return std::isfinite(p.x) && std::isfinite(p.y); }

double cross(PixelPoint o, PixelPoint a, PixelPoint b) {
  return (static_cast<double>(a.x) - o.x) * (static_cast<double>(b.y) - o.y) -
         (static_cast<double>(a.y) - o.y) * (static_cast<double>(b.x) - o.x);
}

// Cap height scale of the font: OpenCV's scale 1 gives a capital of this many pixels.
double font_scale(double cap_height_px, int thickness) {
  static const double unit = [] {
    int base = 0;
    return static_cast<double>(cv::getTextSize("H", kFont, 1.0, 1, &base).height);
  }();
  (void)thickness;
  return std::max(cap_height_px, 1.0) / unit;
}

}  // namespace

ViewTransform::ViewTransform(const Box& view, const PixelRect& rect, bool equal_aspect) : view_(view), rect_(rect) {
  double w = view.hi.x - view.lo.x, h = view.hi.y - view.lo.y;
  if (!(w > 0) || !std::isfinite(w)) w = 1;
  if (!(h > 0) || !std::isfinite(h)) h = 1;
  const double rw = std::max(rect.w, 1), rh = std::max(rect.h, 1);
  const Vec2 c{(view.lo.x + view.hi.x) / 2, (view.lo.y + view.hi.y) / 2};
  if (equal_aspect) {
    const double s = std::min(rw / w, rh / h);
    w = rw / s;
    h = rh / s;
  }
  if (equal_aspect || !(view.hi.x > view.lo.x) || !(view.hi.y > view.lo.y)) {
    view_ = {{c.x - w / 2, c.y - h / 2}, {c.x + w / 2, c.y + h / 2}};
  }
  sx_ = rw / w;
  sy_ = rh / h;
}

// ---- tessellation --------------------------------------------------------------------

void Canvas::add_disc(std::vector<Vertex>& out, PixelPoint c, double r, Color color) const {
  if (!(r > 0) || !finite(c)) return;
  const int n = circle_segments(r);
  PixelPoint prev = pp(c.x + r, c.y);
  for (int i = 1; i <= n; ++i) {
    const double a = kTwoPi * i / n;
    const PixelPoint cur = pp(c.x + r * std::cos(a), c.y + r * std::sin(a));
    out.push_back({c, color});
    out.push_back({prev, color});
    out.push_back({cur, color});
    prev = cur;
  }
}

void Canvas::add_ring(std::vector<Vertex>& out, PixelPoint c, double r, double width, Color color) const {
  if (!(r > 0) || !(width > 0) || !finite(c)) return;
  const double ro = r + width / 2, ri = std::max(0.0, r - width / 2);
  if (ri <= 0) return add_disc(out, c, ro, color);
  const int n = circle_segments(ro);
  double ca = 1, sa = 0;
  for (int i = 1; i <= n; ++i) {
    const double a = kTwoPi * i / n, cb = std::cos(a), sb = std::sin(a);
    const PixelPoint o0 = pp(c.x + ro * ca, c.y + ro * sa), o1 = pp(c.x + ro * cb, c.y + ro * sb);
    const PixelPoint i0 = pp(c.x + ri * ca, c.y + ri * sa), i1 = pp(c.x + ri * cb, c.y + ri * sb);
    out.insert(out.end(), {{o0, color}, {o1, color}, {i1, color}, {o0, color}, {i1, color}, {i0, color}});
    ca = cb;
    sa = sb;
  }
}

void Canvas::add_segment(std::vector<Vertex>& out, PixelPoint a, PixelPoint b, double width, Color color) const {
  if (!finite(a) || !finite(b) || !(width > 0)) return;
  const double dx = static_cast<double>(b.x) - a.x, dy = static_cast<double>(b.y) - a.y;
  const double len = std::hypot(dx, dy);
  if (len < 1e-6) return;
  const double nx = -dy / len * width / 2, ny = dx / len * width / 2;
  const PixelPoint a0 = pp(a.x + nx, a.y + ny), a1 = pp(a.x - nx, a.y - ny);
  const PixelPoint b0 = pp(b.x + nx, b.y + ny), b1 = pp(b.x - nx, b.y - ny);
  out.insert(out.end(), {{a0, color}, {b0, color}, {b1, color}, {a0, color}, {b1, color}, {a1, color}});
}

void Canvas::add_polyline(std::vector<Vertex>& out, std::span<const PixelPoint> pts, double width, Color color,
                          bool closed) const {
  const std::size_t n = pts.size();
  if (n < 2) return;
  const std::size_t segs = closed && n > 2 ? n : n - 1;
  for (std::size_t i = 0; i < segs; ++i) add_segment(out, pts[i], pts[(i + 1) % n], width, color);
  // Round joins for thick opaque lines (a translucent line would show the overlap).
  if (width >= 2.0 && color.a == 255) {
    const std::size_t first = closed && n > 2 ? 0 : 1, last = closed && n > 2 ? n : n - 1;
    for (std::size_t i = first; i < last; ++i) add_disc(out, pts[i], width / 2, color);
  }
}

void Canvas::flush(std::vector<Vertex>& v) {
  if (!v.empty()) draw_triangles(v);
  v.clear();
}

// ---- picture ---------------------------------------------------------------------------

void Canvas::begin(Color background) {
  texts_.clear();
  set_clip(std::nullopt);
  clear(background);
  view_ =
      ViewTransform({{0, 0}, {static_cast<double>(width()), static_cast<double>(height())}}, {0, 0, width(), height()});
}

Image Canvas::render() {
  Image img = compose(texts_);
  texts_.clear();
  return img;
}

std::string Canvas::encode(FigureFormat format) {
  if (!writes(format))
    throw RenderError("the " + backend_name() + " canvas does not write " +
                      (format == FigureFormat::svg   ? "SVG"
                       : format == FigureFormat::pdf ? "PDF"
                                                     : "PNG") +
                      " (a vector format needs the cairo back-end)");
  std::string bytes = encode_picture(format, texts_);
  texts_.clear();
  return bytes;
}

std::string Canvas::encode_picture(FigureFormat format, std::span<const QueuedText> texts) {
  if (format != FigureFormat::png) throw RenderError("the " + backend_name() + " canvas writes PNG only");
  return encode_png(compose(texts));
}

Image Canvas::compose(std::span<const QueuedText> texts) {
  Image img = read_pixels();
  if (img.empty() || texts.empty()) return img;
  cv::Mat dst(img.height, img.width, CV_8UC3, img.bgr.data());
  for (const QueuedText& t : texts) {
    if (t.s.empty()) continue;
    const TextStyle& st = t.style;
    const int thick = std::max(st.thickness, 1);
    const double scale = font_scale(st.height_px, thick);
    int base = 0;
    const cv::Size sz = cv::getTextSize(t.s, kFont, scale, thick, &base);
    const cv::Scalar col(st.color.b, st.color.g, st.color.r);
    if (!st.vertical) {
      double x = t.anchor.x, y = t.anchor.y;
      if (st.h == HAlign::center) x -= sz.width / 2.0;
      if (st.h == HAlign::right) x -= sz.width;
      if (st.v == VAlign::top) y += sz.height;
      if (st.v == VAlign::middle) y += sz.height / 2.0;
      if (st.v == VAlign::bottom) y -= base;
      cv::putText(dst, t.s, cv::Point(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y))), kFont, scale,
                  col, thick, cv::LINE_AA);
      continue;
    }
    // Vertical: draw a coverage mask horizontally, rotate it, blend the colour through it.
    const int pad = thick + 1;
    cv::Mat mask(sz.height + base + 2 * pad, sz.width + 2 * pad, CV_8UC1, cv::Scalar(0));
    cv::putText(mask, t.s, cv::Point(pad, pad + sz.height), kFont, scale, cv::Scalar(255), thick, cv::LINE_AA);
    cv::Mat rot;
    cv::rotate(mask, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
    double x = t.anchor.x, y = t.anchor.y;
    if (st.h == HAlign::center) x -= rot.cols / 2.0;
    if (st.h == HAlign::right) x -= rot.cols;
    if (st.v == VAlign::middle) y -= rot.rows / 2.0;
    if (st.v == VAlign::bottom || st.v == VAlign::baseline) y -= rot.rows;
    const int x0 = static_cast<int>(std::lround(x)), y0 = static_cast<int>(std::lround(y));
    for (int r = 0; r < rot.rows; ++r) {
      const int yy = y0 + r;
      if (yy < 0 || yy >= dst.rows) continue;
      const std::uint8_t* m = rot.ptr<std::uint8_t>(r);
      std::uint8_t* d = dst.ptr<std::uint8_t>(yy);
      for (int c = 0; c < rot.cols; ++c) {
        const int xx = x0 + c;
        if (xx < 0 || xx >= dst.cols || m[c] == 0) continue;
        const int a = m[c];
        std::uint8_t* px = d + 3 * xx;
        px[0] = static_cast<std::uint8_t>((px[0] * (255 - a) + st.color.b * a + 127) / 255);
        px[1] = static_cast<std::uint8_t>((px[1] * (255 - a) + st.color.g * a + 127) / 255);
        px[2] = static_cast<std::uint8_t>((px[2] * (255 - a) + st.color.r * a + 127) / 255);
      }
    }
  }
  return img;
}

// ---- world-space shapes ------------------------------------------------------------------

void Canvas::fill_circle_m(Vec2 c, double radius_m, Color color) {
  fill_circle_px(view_.to_px(c), radius_m * view_.px_per_unit_x(), color);
}

void Canvas::circle_m(Vec2 c, double radius_m, Color color, double width_px) {
  circle_px(view_.to_px(c), radius_m * view_.px_per_unit_x(), color, width_px);
}

void Canvas::fill_circle_px(Vec2 c, double radius_px, Color color) { fill_circle_px(view_.to_px(c), radius_px, color); }

void Canvas::circle_px(Vec2 c, double radius_px, Color color, double width_px) {
  circle_px(view_.to_px(c), radius_px, color, width_px);
}

void Canvas::fill_circles_px(std::span<const Vec2> centres, double radius_px, Color color) {
  to_px_scratch(centres);
  draw_discs(scratch_px_, radius_px, color);
}

void Canvas::circles_px(std::span<const Vec2> centres, double radius_px, Color color, double width_px) {
  to_px_scratch(centres);
  draw_rings(scratch_px_, radius_px, width_px, color);
}

void Canvas::markers(std::span<const Vec2> at, Marker marker, double size_px, Color color, double width_px) {
  to_px_scratch(at);
  draw_markers(scratch_px_, marker, size_px, color, width_px);
}

void Canvas::line(Vec2 a, Vec2 b, Color color, double width_px) {
  line_px(view_.to_px(a), view_.to_px(b), color, width_px);
}

void Canvas::segments(std::span<const Vec2> pairs, Color color, double width_px) {
  to_px_scratch(pairs.first(pairs.size() - pairs.size() % 2));
  std::vector<std::size_t> starts;
  for (std::size_t i = 0; i < scratch_px_.size(); i += 2) starts.push_back(i);
  if (!starts.empty()) draw_strokes(scratch_px_, starts, false, width_px, color);
}

void Canvas::polyline(std::span<const Vec2> points, Color color, double width_px, bool closed) {
  to_px_scratch(points);
  polyline_px(scratch_px_, color, width_px, closed);
}

void Canvas::fill_polygon(std::span<const Vec2> points, Color color) {
  std::vector<PixelPoint> px;
  px.reserve(points.size());
  for (const Vec2& p : points) px.push_back(view_.to_px(p));
  fill_polygon_px(px, color);
}

void Canvas::fill_triangles(std::span<const Vec2> points, Color color) {
  for (std::size_t i = 0; i + 2 < points.size(); i += 3)
    for (std::size_t k = 0; k < 3; ++k) scratch_.push_back({view_.to_px(points[i + k]), color});
  flush(scratch_);
}

void Canvas::to_px_scratch(std::span<const Vec2> points) {
  scratch_px_.clear();
  scratch_px_.reserve(points.size());
  for (const Vec2& p : points) scratch_px_.push_back(view_.to_px(p));
}

// ---- pixel-space shapes ------------------------------------------------------------------

void Canvas::fill_rect_px(const PixelRect& r, Color color) {
  if (r.w <= 0 || r.h <= 0) return;
  const PixelPoint a = pp(r.x, r.y), b = pp(r.right(), r.y), c = pp(r.right(), r.bottom()), d = pp(r.x, r.bottom());
  scratch_.insert(scratch_.end(), {{a, color}, {b, color}, {c, color}, {a, color}, {c, color}, {d, color}});
  flush(scratch_);
}

void Canvas::rect_px(const PixelRect& r, Color color, double width_px) {
  const int w = std::max(1, static_cast<int>(std::lround(width_px)));
  if (r.w <= 2 * w || r.h <= 2 * w) return fill_rect_px(r, color);
  fill_rect_px({r.x, r.y, r.w, w}, color);
  fill_rect_px({r.x, r.bottom() - w, r.w, w}, color);
  fill_rect_px({r.x, r.y + w, w, r.h - 2 * w}, color);
  fill_rect_px({r.right() - w, r.y + w, w, r.h - 2 * w}, color);
}

void Canvas::line_px(PixelPoint a, PixelPoint b, Color color, double width_px) {
  const PixelPoint p[] = {a, b};
  const std::size_t start[] = {0};
  draw_strokes(p, start, false, width_px, color);
}

void Canvas::polyline_px(std::span<const PixelPoint> points, Color color, double width_px, bool closed) {
  if (points.size() < 2) return;
  const std::size_t start[] = {0};
  draw_strokes(points, start, closed && points.size() > 2, width_px, color);
}

void Canvas::fill_polygon_px(std::span<const PixelPoint> points, Color color) {
  std::vector<PixelPoint> p;
  for (const PixelPoint& q : points)
    if (finite(q) && (p.empty() || q.x != p.back().x || q.y != p.back().y)) p.push_back(q);
  if (p.size() > 1 && p.front().x == p.back().x && p.front().y == p.back().y) p.pop_back();
  if (p.size() < 3) return;
  draw_polygon(p, color);
}

void Canvas::fill_circle_px(PixelPoint c, double radius_px, Color color) {
  const PixelPoint one[] = {c};
  draw_discs(one, radius_px, color);
}

void Canvas::circle_px(PixelPoint c, double radius_px, Color color, double width_px) {
  const PixelPoint one[] = {c};
  draw_rings(one, radius_px, width_px, color);
}

void Canvas::marker_px(PixelPoint c, Marker marker, double size_px, Color color, double width_px) {
  const PixelPoint one[] = {c};
  draw_markers(one, marker, size_px, color, width_px);
}

void Canvas::draw_markers(std::span<const PixelPoint> centres, Marker m, double size, Color color, double width) {
  const double h = size / 2;
  if (m == Marker::dot) return draw_discs(centres, h, color);
  if (m == Marker::circle) return draw_rings(centres, std::max(h - width / 2, width / 2), width, color);
  std::vector<PixelPoint> pts;
  std::vector<std::size_t> starts;
  for (const PixelPoint& c : centres) {
    if (!finite(c)) continue;
    starts.push_back(pts.size());
    switch (m) {
      case Marker::square: {
        const double s = h * 0.85;
        pts.insert(pts.end(), {pp(c.x - s, c.y - s), pp(c.x + s, c.y - s), pp(c.x + s, c.y + s), pp(c.x - s, c.y + s)});
        break;
      }
      case Marker::diamond:
        pts.insert(pts.end(), {pp(c.x, c.y - h), pp(c.x + h, c.y), pp(c.x, c.y + h), pp(c.x - h, c.y)});
        break;
      case Marker::triangle:
        pts.insert(pts.end(),
                   {pp(c.x, c.y - h), pp(c.x + h * 0.866, c.y + h * 0.5), pp(c.x - h * 0.866, c.y + h * 0.5)});
        break;
      case Marker::plus:
        pts.insert(pts.end(), {pp(c.x - h, c.y), pp(c.x + h, c.y)});
        starts.push_back(pts.size());
        pts.insert(pts.end(), {pp(c.x, c.y - h), pp(c.x, c.y + h)});
        break;
      case Marker::cross:
      default: {
        const double d = h * 0.8;
        pts.insert(pts.end(), {pp(c.x - d, c.y - d), pp(c.x + d, c.y + d)});
        starts.push_back(pts.size());
        pts.insert(pts.end(), {pp(c.x - d, c.y + d), pp(c.x + d, c.y - d)});
        break;
      }
    }
  }
  if (starts.empty()) return;
  const bool closed = m == Marker::square || m == Marker::diamond || m == Marker::triangle;
  draw_strokes(pts, starts, closed, width, color);
}

// ---- default shape hooks: triangles ------------------------------------------------------

void Canvas::draw_discs(std::span<const PixelPoint> centres, double radius, Color color) {
  for (const PixelPoint& c : centres) add_disc(scratch_, c, radius, color);
  flush(scratch_);
}

void Canvas::draw_rings(std::span<const PixelPoint> centres, double radius, double width, Color color) {
  for (const PixelPoint& c : centres) add_ring(scratch_, c, radius, width, color);
  flush(scratch_);
}

void Canvas::draw_strokes(std::span<const PixelPoint> points, std::span<const std::size_t> starts, bool closed,
                          double width, Color color) {
  for (std::size_t i = 0; i < starts.size(); ++i) {
    const std::size_t b = starts[i], e = i + 1 < starts.size() ? starts[i + 1] : points.size();
    if (b < e && e <= points.size()) add_polyline(scratch_, points.subspan(b, e - b), width, color, closed);
  }
  flush(scratch_);
}

void Canvas::draw_polygon(std::span<const PixelPoint> points, Color color) {
  // Ear clipping: O(n^2) per ear, fine for the small polygons of figures.
  std::vector<PixelPoint> p(points.begin(), points.end());
  if (p.size() < 3) return;
  double area = 0;
  for (std::size_t i = 0; i < p.size(); ++i) area += cross({0, 0}, p[i], p[(i + 1) % p.size()]);
  if (area < 0) std::reverse(p.begin(), p.end());
  std::vector<std::size_t> idx(p.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::size_t guard = 0;
  while (idx.size() > 3 && guard < 4 * p.size() * p.size()) {
    bool clipped = false;
    for (std::size_t k = 0; k < idx.size(); ++k, ++guard) {
      const std::size_t i0 = idx[(k + idx.size() - 1) % idx.size()], i1 = idx[k], i2 = idx[(k + 1) % idx.size()];
      if (cross(p[i0], p[i1], p[i2]) <= 0) continue;  // reflex or degenerate
      bool inside = false;
      for (std::size_t j : idx) {
        if (j == i0 || j == i1 || j == i2) continue;
        if (cross(p[i0], p[i1], p[j]) >= 0 && cross(p[i1], p[i2], p[j]) >= 0 && cross(p[i2], p[i0], p[j]) >= 0) {
          inside = true;
          break;
        }
      }
      if (inside) continue;
      scratch_.insert(scratch_.end(), {{p[i0], color}, {p[i1], color}, {p[i2], color}});
      idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(k));
      clipped = true;
      break;
    }
    if (!clipped) break;  // not simple: draw what remains as a fan
  }
  for (std::size_t k = 1; k + 1 < idx.size(); ++k)
    scratch_.insert(scratch_.end(), {{p[idx[0]], color}, {p[idx[k]], color}, {p[idx[k + 1]], color}});
  flush(scratch_);
}

// ---- text ---------------------------------------------------------------------------------

void Canvas::text(PixelPoint anchor, std::string s, const TextStyle& style) {
  texts_.push_back({anchor, std::move(s), style});
}

PixelPoint Canvas::text_size(const std::string& s, const TextStyle& style) const {
  if (s.empty()) return {0, 0};
  return measure_text(s, style);
}

PixelPoint Canvas::measure_text(const std::string& s, const TextStyle& style) const {
  const int thick = std::max(style.thickness, 1);
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, kFont, font_scale(style.height_px, thick), thick, &base);
  const PixelPoint r{static_cast<float>(sz.width), static_cast<float>(sz.height + base)};
  return style.vertical ? PixelPoint{r.y, r.x} : r;
}

}  // namespace amm
