#include "render/cairo_canvas.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "render/image.h"

namespace amm {

namespace {

constexpr double kTwoPi = 2.0 * M_PI;
constexpr const char* kFontFamily = "DejaVu Sans";

bool finite(PixelPoint p) { return std::isfinite(p.x) && std::isfinite(p.y); }

void check(cairo_status_t status, const char* what) {
  if (status != CAIRO_STATUS_SUCCESS)
    throw RenderError(std::string("cairo canvas: ") + what + " failed: " + cairo_status_to_string(status));
}

void set_colour(cairo_t* cr, Color c) { cairo_set_source_rgba(cr, c.r / 255.0, c.g / 255.0, c.b / 255.0, c.a / 255.0); }

// The Hershey font of the raster path has ASCII only; cairo needs valid UTF-8. Every
// other byte prints as '?', as it does there.
std::string ascii(const std::string& s) {
  std::string out = s;
  for (char& c : out)
    if (static_cast<unsigned char>(c) >= 0x80 || (static_cast<unsigned char>(c) < 0x20)) c = '?';
  return out;
}

// A text's font and box: the font size that gives the asked cap height, its advance
// width, cap height and descent (px).
struct TextBox {
  double size = 1, width = 0, cap = 0, descent = 0;
};

TextBox text_box(cairo_t* cr, const std::string& s, const TextStyle& st) {
  cairo_select_font_face(cr, kFontFamily, CAIRO_FONT_SLANT_NORMAL,
                         st.thickness >= 2 ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 100.0);
  cairo_text_extents_t h;
  cairo_text_extents(cr, "H", &h);
  TextBox b;
  const double cap100 = h.height > 0 ? h.height : 72.9;
  b.cap = std::max(st.height_px, 1.0);
  b.size = 100.0 * b.cap / cap100;
  cairo_set_font_size(cr, b.size);
  cairo_font_extents_t fe;
  cairo_font_extents(cr, &fe);
  cairo_text_extents_t te;
  cairo_text_extents(cr, s.c_str(), &te);
  b.width = te.x_advance;
  b.descent = fe.descent;
  return b;
}

// Draws one text with the same anchor rules as the raster path (canvas.cpp).
void draw_text(cairo_t* cr, PixelPoint anchor, const std::string& raw, const TextStyle& st) {
  const std::string s = ascii(raw);
  if (s.empty()) return;
  const TextBox b = text_box(cr, s, st);
  set_colour(cr, st.color);
  double x = anchor.x, y = anchor.y;
  cairo_save(cr);
  if (!st.vertical) {
    if (st.h == HAlign::center) x -= b.width / 2;
    if (st.h == HAlign::right) x -= b.width;
    if (st.v == VAlign::top) y += b.cap;
    if (st.v == VAlign::middle) y += b.cap / 2;
    if (st.v == VAlign::bottom) y -= b.descent;
    cairo_move_to(cr, x, y);
  } else {
    // Rotated 90 degrees counter-clockwise: the box is (cap + descent) wide and `width`
    // high; the anchor names its edges as in the raster path.
    const double bw = b.cap + b.descent, bh = b.width;
    if (st.h == HAlign::center) x -= bw / 2;
    if (st.h == HAlign::right) x -= bw;
    if (st.v == VAlign::middle) y -= bh / 2;
    if (st.v == VAlign::bottom || st.v == VAlign::baseline) y -= bh;
    cairo_translate(cr, x + b.cap, y + bh);
    cairo_rotate(cr, -M_PI / 2);
    cairo_move_to(cr, 0, 0);
  }
  cairo_show_text(cr, s.c_str());
  cairo_restore(cr);
}

cairo_status_t append(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

class CairoCanvas final : public Canvas {
 public:
  explicit CairoCanvas(const CanvasDef& def) {
    check_size(def.width, def.height);
    w_ = def.width;
    h_ = def.height;
    measure_surface_ = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 1, 1);
    measure_ = cairo_create(measure_surface_);
    try {
      check(cairo_status(measure_), "cairo_create (text measuring)");
      start();
    } catch (...) {
      release();
      throw;
    }
  }
  ~CairoCanvas() override { release(); }

  std::string backend_name() const override {
    return std::string("cairo ") + cairo_version_string() + " (vector: SVG, PDF; and PNG)";
  }
  int width() const override { return w_; }
  int height() const override { return h_; }
  int samples() const override { return 1; }  // analytic coverage, no samples
  bool writes(FigureFormat) const override { return true; }

  void resize(int width, int height) override {
    if (width == w_ && height == h_) return;
    check_size(width, height);
    w_ = width;
    h_ = height;
    start();
  }

  // A fresh recording: what was drawn before is dropped, not painted over, so a file
  // holds only the last picture.
  void clear(Color c) override {
    start();
    cairo_save(cr_);
    cairo_set_operator(cr_, CAIRO_OPERATOR_SOURCE);
    set_colour(cr_, c);
    cairo_paint(cr_);
    cairo_restore(cr_);
    apply_clip();
  }

  void set_clip(const std::optional<PixelRect>& rect) override {
    clip_ = rect;
    apply_clip();
  }

  // Triangles of one colour in a row become one path filled once (their union).
  void draw_triangles(std::span<const Vertex> v) override {
    const std::size_t n = v.size() - v.size() % 3;
    std::size_t i = 0;
    while (i < n) {
      const Color c = v[i].c;
      cairo_new_path(cr_);
      std::size_t j = i;
      for (; j < n && v[j].c == c; j += 3) {
        PixelPoint a = v[j].p, b = v[j + 1].p, d = v[j + 2].p;
        if (!finite(a) || !finite(b) || !finite(d)) continue;
        // One orientation for all, so the non-zero rule fills the union.
        const double cr = (static_cast<double>(b.x) - a.x) * (static_cast<double>(d.y) - a.y) -
                          (static_cast<double>(b.y) - a.y) * (static_cast<double>(d.x) - a.x);
        if (cr == 0) continue;
        if (cr < 0) std::swap(b, d);
        cairo_move_to(cr_, a.x, a.y);
        cairo_line_to(cr_, b.x, b.y);
        cairo_line_to(cr_, d.x, d.y);
        cairo_close_path(cr_);
      }
      set_colour(cr_, c);
      cairo_fill(cr_);
      i = j;
    }
  }

  Image read_pixels() override { return rasterize({}); }

 protected:
  void draw_discs(std::span<const PixelPoint> centres, double radius, Color color) override {
    if (!(radius > 0)) return;
    cairo_new_path(cr_);
    for (const PixelPoint& c : centres) {
      if (!finite(c)) continue;
      cairo_new_sub_path(cr_);
      cairo_arc(cr_, c.x, c.y, radius, 0, kTwoPi);
    }
    set_colour(cr_, color);
    cairo_fill(cr_);
  }

  void draw_rings(std::span<const PixelPoint> centres, double radius, double width, Color color) override {
    if (!(radius > 0) || !(width > 0)) return;
    if (radius - width / 2 <= 0) return draw_discs(centres, radius + width / 2, color);
    cairo_new_path(cr_);
    for (const PixelPoint& c : centres) {
      if (!finite(c)) continue;
      cairo_new_sub_path(cr_);
      cairo_arc(cr_, c.x, c.y, radius, 0, kTwoPi);
      cairo_close_path(cr_);
    }
    stroke(width, color);
  }

  void draw_strokes(std::span<const PixelPoint> points, std::span<const std::size_t> starts, bool closed, double width,
                    Color color) override {
    if (!(width > 0)) return;
    cairo_new_path(cr_);
    for (std::size_t i = 0; i < starts.size(); ++i) {
      const std::size_t b = starts[i],
                        e = std::min(i + 1 < starts.size() ? starts[i + 1] : points.size(), points.size());
      if (e < b + 2) continue;
      bool open = false;  // a non-finite point breaks the subpath, as a gap
      for (std::size_t k = b; k < e; ++k) {
        const PixelPoint p = points[k];
        if (!finite(p)) {
          open = false;
          continue;
        }
        if (!open)
          cairo_move_to(cr_, p.x, p.y);
        else
          cairo_line_to(cr_, p.x, p.y);
        open = true;
      }
      if (closed && e - b > 2) cairo_close_path(cr_);
    }
    stroke(width, color);
  }

  void draw_polygon(std::span<const PixelPoint> points, Color color) override {
    cairo_new_path(cr_);
    for (std::size_t k = 0; k < points.size(); ++k) {
      if (k == 0)
        cairo_move_to(cr_, points[k].x, points[k].y);
      else
        cairo_line_to(cr_, points[k].x, points[k].y);
    }
    cairo_close_path(cr_);
    set_colour(cr_, color);
    cairo_fill(cr_);
  }

  PixelPoint measure_text(const std::string& s, const TextStyle& style) const override {
    const TextBox b = text_box(measure_, ascii(s), style);
    const PixelPoint r{static_cast<float>(b.width), static_cast<float>(b.cap + b.descent)};
    return style.vertical ? PixelPoint{r.y, r.x} : r;
  }

  Image compose(std::span<const QueuedText> texts) override { return rasterize(texts); }

  std::string encode_picture(FigureFormat format, std::span<const QueuedText> texts) override {
    if (format == FigureFormat::png) return encode_png(rasterize(texts));
    check(cairo_status(cr_), "drawing");
    std::string bytes;
    cairo_surface_t* target = nullptr;
    if (format == FigureFormat::svg) {
      target = cairo_svg_surface_create_for_stream(append, &bytes, w_, h_);
      cairo_svg_surface_restrict_to_version(target, CAIRO_SVG_VERSION_1_1);
      cairo_svg_surface_set_document_unit(target, CAIRO_SVG_UNIT_PX);
    } else {
      target = cairo_pdf_surface_create_for_stream(append, &bytes, w_, h_);
      cairo_pdf_surface_set_metadata(target, CAIRO_PDF_METADATA_CREATOR, "amm");
      // No creation date (an empty one drops it), so a run's PDF has the same bytes every time.
      cairo_pdf_surface_set_metadata(target, CAIRO_PDF_METADATA_CREATE_DATE, "");
    }
    cairo_t* cr = cairo_create(target);
    cairo_set_source_surface(cr, recording_, 0, 0);
    cairo_paint(cr);
    for (const QueuedText& t : texts) draw_text(cr, t.anchor, t.s, t.style);
    cairo_show_page(cr);
    const cairo_status_t status = cairo_status(cr);
    cairo_destroy(cr);
    cairo_surface_finish(target);
    const cairo_status_t surface_status = cairo_surface_status(target);
    cairo_surface_destroy(target);
    const char* what = format == FigureFormat::svg ? "writing SVG" : "writing PDF";
    check(status, what);
    check(surface_status, what);
    return bytes;
  }

 private:
  static void check_size(int w, int h) {
    if (w <= 0 || h <= 0 || w > 32767 || h > 32767)
      throw RenderError("cairo canvas: bad size " + std::to_string(w) + "x" + std::to_string(h) +
                        " (each side must be 1..32767 px)");
  }

  void start() {
    drop_recording();
    const cairo_rectangle_t extents{0, 0, static_cast<double>(w_), static_cast<double>(h_)};
    recording_ = cairo_recording_surface_create(CAIRO_CONTENT_COLOR_ALPHA, &extents);
    cr_ = cairo_create(recording_);
    check(cairo_status(cr_), "cairo_recording_surface_create");
    cairo_set_line_join(cr_, CAIRO_LINE_JOIN_ROUND);
    cairo_set_line_cap(cr_, CAIRO_LINE_CAP_BUTT);
    cairo_set_fill_rule(cr_, CAIRO_FILL_RULE_WINDING);
    apply_clip();
  }

  void stroke(double width, Color color) {
    cairo_set_line_width(cr_, width);
    set_colour(cr_, color);
    cairo_stroke(cr_);
  }

  void apply_clip() {
    cairo_reset_clip(cr_);
    if (!clip_) return;
    cairo_new_path(cr_);
    cairo_rectangle(cr_, clip_->x, clip_->y, std::max(0, clip_->w), std::max(0, clip_->h));
    cairo_clip(cr_);
  }

  // The recording (and `texts` on top) on an image: B, G, R bytes of cairo's
  // premultiplied ARGB32 (the pictures have an opaque background).
  Image rasterize(std::span<const QueuedText> texts) {
    check(cairo_status(cr_), "drawing");
    cairo_surface_t* img = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w_, h_);
    cairo_t* cr = cairo_create(img);
    cairo_set_source_surface(cr, recording_, 0, 0);
    cairo_paint(cr);
    for (const QueuedText& t : texts) draw_text(cr, t.anchor, t.s, t.style);
    const cairo_status_t status = cairo_status(cr);
    cairo_destroy(cr);
    cairo_surface_flush(img);
    Image out;
    if (status == CAIRO_STATUS_SUCCESS) {
      out.width = w_;
      out.height = h_;
      out.bgr.resize(static_cast<std::size_t>(w_) * h_ * 3);
      const unsigned char* data = cairo_image_surface_get_data(img);
      const int stride = cairo_image_surface_get_stride(img);
      for (int y = 0; y < h_; ++y) {
        const unsigned char* row = data + static_cast<std::ptrdiff_t>(y) * stride;
        std::uint8_t* dst = out.bgr.data() + static_cast<std::size_t>(y) * w_ * 3;
        for (int x = 0; x < w_; ++x) {
          std::uint32_t px;
          std::memcpy(&px, row + 4 * x, 4);
          dst[3 * x + 0] = static_cast<std::uint8_t>(px & 0xff);
          dst[3 * x + 1] = static_cast<std::uint8_t>((px >> 8) & 0xff);
          dst[3 * x + 2] = static_cast<std::uint8_t>((px >> 16) & 0xff);
        }
      }
    }
    cairo_surface_destroy(img);
    check(status, "rasterizing");
    return out;
  }

  void drop_recording() noexcept {
    if (cr_) cairo_destroy(cr_);
    if (recording_) cairo_surface_destroy(recording_);
    cr_ = nullptr;
    recording_ = nullptr;
  }

  void release() noexcept {
    drop_recording();
    if (measure_) cairo_destroy(measure_);
    if (measure_surface_) cairo_surface_destroy(measure_surface_);
    measure_ = nullptr;
    measure_surface_ = nullptr;
  }

  int w_ = 0, h_ = 0;
  cairo_surface_t* recording_ = nullptr;
  cairo_t* cr_ = nullptr;
  cairo_surface_t* measure_surface_ = nullptr;
  cairo_t* measure_ = nullptr;  // text metrics (measure_text is const; the context is scratch)
  std::optional<PixelRect> clip_;
};

}  // namespace

std::unique_ptr<Canvas> make_cairo_canvas(const CanvasDef& def) { return std::make_unique<CairoCanvas>(def); }

}  // namespace amm
