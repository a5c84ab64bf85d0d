// An off-screen 2D drawing surface: world-space shapes through a small back-end
// interface, text on top, read back as an Image or written as a PNG, SVG or PDF file.
//
// Promise: pixel coordinates have their origin at the top-left corner of the image, x
// right, y down; pixel (i, j) covers [i, i+1) x [j, j+1). World coordinates (metres, or
// any data units) are mapped through the current ViewTransform, y up. Shapes are
// alpha-blended ("source over") in the order they are drawn and clipped to the clip
// rectangle; text is queued and drawn over the finished shapes when render() or encode()
// is called, so text is always on top. A back-end implements the pure virtual functions
// below (clear, clip, triangles, read-back); everything else (circles, markers, thick
// lines, polygons, text) is built on them here, so a new raster back-end (for example EGL
// surfaceless, the successor of OSMesa) is a few dozen lines. A vector back-end (cairo:
// SVG and PDF) also overrides the protected shape hooks (discs, rings, strokes, polygons)
// and the text hooks, so that circles stay circles and lines stay strokes in the file;
// the figures call the same drawing functions whatever the back-end.
//
// Thread safety: a Canvas is used by one thread at a time. Different canvases may be used
// from different threads at once (each back-end context is current per thread), and
// several canvases may be interleaved in one thread (each call makes its own context
// current). Creation and destruction are serialized internally.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/geometry.h"
#include "render/color.h"
#include "render/image.h"

namespace amm {

// Anything that goes wrong while rendering: no context, a GL error, a bad size, an
// encoder that will not open. The message says what and, where known, why.
struct RenderError : Error {
  using Error::Error;
};

struct PixelPoint {
  float x = 0, y = 0;
};

struct PixelRect {
  int x = 0, y = 0, w = 0, h = 0;
  int right() const { return x + w; }
  int bottom() const { return y + h; }
  bool contains(PixelPoint p) const { return p.x >= x && p.x < right() && p.y >= y && p.y < bottom(); }
};

// What a back-end draws: a position in pixels and a colour (laid out x, y, r, g, b, a).
struct Vertex {
  PixelPoint p;
  Color c;
};

// World (data) box -> pixel rectangle, world y up. With equal aspect (maps, episode
// frames) the box is grown about its centre along one axis so that one metre is the same
// number of pixels in x and y; without (plots) each axis is scaled on its own.
class ViewTransform {
 public:
  ViewTransform() = default;
  ViewTransform(const Box& view, const PixelRect& rect, bool equal_aspect = true);

  PixelPoint to_px(Vec2 w) const {
    return {static_cast<float>(rect_.x + (w.x - view_.lo.x) * sx_),
            static_cast<float>(rect_.y + (view_.hi.y - w.y) * sy_)};
  }
  Vec2 to_world(PixelPoint p) const { return {view_.lo.x + (p.x - rect_.x) / sx_, view_.hi.y - (p.y - rect_.y) / sy_}; }
  double px_per_unit_x() const { return sx_; }
  double px_per_unit_y() const { return sy_; }
  const Box& view() const { return view_; }  // the effective (possibly grown) box
  const PixelRect& rect() const { return rect_; }

 private:
  Box view_{{0, 0}, {1, 1}};
  PixelRect rect_{0, 0, 1, 1};
  double sx_ = 1, sy_ = 1;
};

enum class Marker { dot, circle, square, diamond, triangle, plus, cross };

enum class HAlign { left, center, right };
enum class VAlign { top, middle, baseline, bottom };

struct TextStyle {
  double height_px = 13;  // height of a capital letter
  Color color = colors::black;
  HAlign h = HAlign::left;
  VAlign v = VAlign::baseline;
  bool vertical = false;  // rotated 90 degrees counter-clockwise (reads bottom to top)
  int thickness = 1;      // stroke width in pixels (2 = bold)
};

enum class AntiAlias {
  none,
  supersample,  // draw at k x k the size, average down (on llvmpipe: the fast one)
  multisample,  // GL multisampling (MSAA), resolved before read-back
};

struct CanvasDef {
  int width = 800;   // px
  int height = 600;  // px
  AntiAlias antialias = AntiAlias::supersample;
  // Samples per pixel. Supersampling: rounded down to a square, k x k (4 = 2x2, 9 = 3x3);
  // multisampling: reduced to what the driver supports (llvmpipe: 4). 1 or less = none.
  int samples = 4;
  // "osmesa" (raster: PNG) or "cairo" (vector: SVG and PDF, and PNG); see make_canvas.
  std::string backend = "osmesa";
};

// The file formats of a picture: PNG from every back-end, SVG and PDF from a vector one.
enum class FigureFormat { png, svg, pdf };

class Canvas {
 public:
  virtual ~Canvas() = default;
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  // ---- The back-end interface -------------------------------------------------------
  virtual std::string backend_name() const = 0;  // e.g. "osmesa (llvmpipe ...)"
  virtual int width() const = 0;
  virtual int height() const = 0;
  virtual int samples() const = 0;  // anti-aliasing samples per pixel in use (1 = none)
  // New size; the pixels are undefined until the next clear(). Throws RenderError for a
  // size the back-end cannot hold.
  virtual void resize(int width, int height) = 0;
  // Fills the whole canvas (ignores the clip rectangle).
  virtual void clear(Color c) = 0;
  // Restricts drawing to `rect` (intersected with the canvas); nullopt = whole canvas.
  virtual void set_clip(const std::optional<PixelRect>& rect) = 0;
  // A triangle list (3 vertices per triangle, any winding), alpha-blended.
  virtual void draw_triangles(std::span<const Vertex> vertices) = 0;
  // The shapes drawn so far (no text), top row first.
  virtual Image read_pixels() = 0;

  // Whether encode() can write `format` (PNG: always).
  virtual bool writes(FigureFormat format) const { return format == FigureFormat::png; }

  // ---- Picture ------------------------------------------------------------------------
  // Starts a picture: clears to `background`, drops queued text, resets clip and view.
  void begin(Color background = colors::white);
  // read_pixels() with the queued text drawn on top; the queue is emptied.
  Image render();
  // The picture (shapes and queued text) as the bytes of a `format` file; the queue is
  // emptied. RenderError when the back-end does not write that format (see writes()).
  std::string encode(FigureFormat format);

  // ---- View ---------------------------------------------------------------------------
  void set_view(const ViewTransform& view) { view_ = view; }
  void set_view(const Box& world, const PixelRect& rect, bool equal_aspect = true) {
    view_ = ViewTransform(world, rect, equal_aspect);
  }
  const ViewTransform& view() const { return view_; }
  PixelPoint to_px(Vec2 w) const { return view_.to_px(w); }

  // ---- Shapes at world positions --------------------------------------------------------
  // Sizes ending in _m are world units (scaled by the view, x axis); _px are pixels.
  void fill_circle_m(Vec2 c, double radius_m, Color color);
  void circle_m(Vec2 c, double radius_m, Color color, double width_px = 1);
  void fill_circle_px(Vec2 c, double radius_px, Color color);
  void circle_px(Vec2 c, double radius_px, Color color, double width_px = 1);
  // Many equal discs or rings in one draw call (poles, detections).
  void fill_circles_px(std::span<const Vec2> centres, double radius_px, Color color);
  void circles_px(std::span<const Vec2> centres, double radius_px, Color color, double width_px = 1);
  // Markers of `size_px` (about the diameter); open ones drawn with lines of width_px.
  void markers(std::span<const Vec2> at, Marker marker, double size_px, Color color, double width_px = 1.5);
  void line(Vec2 a, Vec2 b, Color color, double width_px = 1);
  // Independent segments: points 0-1, 2-3, ... (an odd last point is ignored).
  void segments(std::span<const Vec2> pairs, Color color, double width_px = 1);
  void polyline(std::span<const Vec2> points, Color color, double width_px = 1, bool closed = false);
  // A simple (non-self-intersecting) polygon, convex or not.
  void fill_polygon(std::span<const Vec2> points, Color color);
  // A triangle list in world coordinates (3 points per triangle), one draw call.
  void fill_triangles(std::span<const Vec2> points, Color color);

  // ---- Shapes at pixel positions --------------------------------------------------------
  void fill_rect_px(const PixelRect& r, Color color);
  void rect_px(const PixelRect& r, Color color, double width_px = 1);  // inside the rect
  void line_px(PixelPoint a, PixelPoint b, Color color, double width_px = 1);
  void polyline_px(std::span<const PixelPoint> points, Color color, double width_px = 1, bool closed = false);
  void fill_polygon_px(std::span<const PixelPoint> points, Color color);
  void fill_circle_px(PixelPoint c, double radius_px, Color color);
  void circle_px(PixelPoint c, double radius_px, Color color, double width_px = 1);
  void marker_px(PixelPoint c, Marker marker, double size_px, Color color, double width_px = 1.5);

  // ---- Text (raster: OpenCV's Hershey simplex font; cairo: DejaVu Sans) ----------------
  void text(PixelPoint anchor, std::string s, const TextStyle& style = {});
  // Width and height (cap height + descent) of the text's box, as drawn by this back-end.
  PixelPoint text_size(const std::string& s, const TextStyle& style = {}) const;

 protected:
  Canvas() = default;

  struct QueuedText {
    PixelPoint anchor;
    std::string s;
    TextStyle style;
  };

  // ---- Optional back-end hooks ---------------------------------------------------------
  // Pixel coordinates. The defaults tessellate into triangles for draw_triangles() (the
  // raster path); a vector back-end draws the same shapes natively.
  // Filled discs of one radius.
  virtual void draw_discs(std::span<const PixelPoint> centres, double radius, Color color);
  // Rings: circles of `radius` stroked `width` wide (a ring whose inner radius would be
  // <= 0 is a disc of radius + width / 2).
  virtual void draw_rings(std::span<const PixelPoint> centres, double radius, double width, Color color);
  // Stroked paths of `width` px, butt ends, round joins: subpath i is points[starts[i]]
  // up to (not including) points[starts[i + 1]], the last one to the end; `closed` joins
  // each subpath's last point to its first.
  virtual void draw_strokes(std::span<const PixelPoint> points, std::span<const std::size_t> starts, bool closed,
                            double width, Color color);
  // A filled simple polygon (finite points, no repeated neighbours, at least 3).
  virtual void draw_polygon(std::span<const PixelPoint> points, Color color);
  // The box of a text as this back-end draws it (see text_size()).
  virtual PixelPoint measure_text(const std::string& s, const TextStyle& style) const;
  // read_pixels() with `texts` drawn on top.
  virtual Image compose(std::span<const QueuedText> texts);
  // The picture with `texts` on top as a file's bytes (the default: PNG of compose()).
  virtual std::string encode_picture(FigureFormat format, std::span<const QueuedText> texts);

 private:
  void add_disc(std::vector<Vertex>& out, PixelPoint c, double r, Color color) const;
  void add_ring(std::vector<Vertex>& out, PixelPoint c, double r, double width, Color color) const;
  void add_segment(std::vector<Vertex>& out, PixelPoint a, PixelPoint b, double width, Color color) const;
  void add_polyline(std::vector<Vertex>& out, std::span<const PixelPoint> pts, double width, Color color,
                    bool closed) const;
  void draw_markers(std::span<const PixelPoint> centres, Marker m, double size, Color color, double width);
  void to_px_scratch(std::span<const Vec2> points);
  void flush(std::vector<Vertex>& v);

  ViewTransform view_;
  std::vector<QueuedText> texts_;
  std::vector<Vertex> scratch_;
  std::vector<PixelPoint> scratch_px_;
};

// A canvas of the back-end named in def.backend ("osmesa", "cairo"); RenderError for an
// unknown name or when the back-end cannot create a context. Needs no display (no
// DISPLAY variable, no GPU).
std::unique_ptr<Canvas> make_canvas(const CanvasDef& def = {});

// The back-end that draws `format`: "osmesa" (the raster path) for PNG, "cairo" for SVG
// and PDF.
std::string canvas_backend_for(FigureFormat format);

}  // namespace amm
