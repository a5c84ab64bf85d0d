// render/cairo_canvas.h: the vector back-end draws what the OSMesa one draws.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "render/canvas.h"
#include "tests/support/render_support.h"

namespace amm {
namespace {

using namespace amm::test;

std::unique_ptr<Canvas> canvas_of(const std::string& backend, int w, int h) {
  CanvasDef d;
  d.width = w;
  d.height = h;
  d.backend = backend;
  return make_canvas(d);
}

// Every shape of the drawing API once, with blending and a clip.
void draw_scene(Canvas& c) {
  c.begin(colors::white);
  c.set_view({{0, 0}, {30, 20}}, {0, 0, 300, 200});
  c.fill_circle_m({4, 16}, 2.5, colors::red);
  c.circle_m({10, 16}, 2.5, colors::blue, 3);
  const Vec2 dots[] = {{15, 17}, {17, 17}, {19, 17}};
  c.fill_circles_px(dots, 4, colors::green);
  c.circles_px(dots, 8, colors::orange, 1.5);
  int k = 0;
  for (Marker m :
       {Marker::dot, Marker::circle, Marker::square, Marker::diamond, Marker::triangle, Marker::plus, Marker::cross}) {
    const Vec2 at[] = {{3.0 + 3 * k++, 11}};
    c.markers(at, m, 16, colors::purple, 2);
  }
  c.line({1, 8}, {29, 8}, colors::black, 3);
  const Vec2 segs[] = {{1, 6}, {8, 6}, {10, 6}, {16, 4}};
  c.segments(segs, colors::brown, 2);
  const Vec2 zig[] = {{18, 2}, {21, 7}, {24, 2}, {27, 7}};
  c.polyline(zig, colors::cyan, 4);
  const Vec2 l_shape[] = {{1, 1}, {9, 1}, {9, 2.5}, {4, 2.5}, {4, 5}, {1, 5}};
  c.fill_polygon(l_shape, colors::olive);
  // A band of two triangles per step, translucent, over the line.
  std::vector<Vec2> band;
  for (int t = 0; t < 10; ++t)
    band.insert(band.end(), {{10.0 + t, 7}, {11.0 + t, 7}, {11.0 + t, 9}, {10.0 + t, 7}, {11.0 + t, 9}, {10.0 + t, 9}});
  c.fill_triangles(band, colors::blue.with_alpha(0.3));
  c.rect_px({200, 150, 90, 40}, colors::dark_grey, 2);
  c.set_clip(PixelRect{250, 160, 30, 20});
  c.fill_rect_px({200, 150, 90, 40}, colors::pink);
  c.set_clip(std::nullopt);
}

TEST(RenderCairoCanvas, DrawsTheSameShapesAsTheOsmesaCanvas) {
  auto gl = canvas_of("osmesa", 300, 200);
  auto vec = canvas_of("cairo", 300, 200);
  EXPECT_NE(vec->backend_name().find("cairo"), std::string::npos);
  draw_scene(*gl);
  draw_scene(*vec);
  const Image a = gl->render(), b = vec->render();
  ASSERT_EQ(b.width, 300);
  ASSERT_EQ(b.height, 200);
  // Anti-aliasing differs along edges only.
  EXPECT_GT(agreement(a, b, 40), 0.985);
  // Colour by colour, the areas agree (thin strokes within a fifth: their edges differ).
  const PixelRect all{0, 0, 300, 200}, marker_row{0, 75, 300, 30};
  for (const Color c :
       {colors::red, colors::blue, colors::green, colors::black, colors::olive, colors::cyan, colors::pink}) {
    const int na = count_near(a, all, c, 30), nb = count_near(b, all, c, 30);
    EXPECT_NEAR(nb, na, std::max(12.0, 0.2 * na)) << int(c.r) << "," << int(c.g) << "," << int(c.b);
  }
  // Thin strokes: counted with their anti-aliased edges (2x2 supersampling has only quarter steps).
  const int ma = count_near(a, marker_row, colors::purple, 60), mb = count_near(b, marker_row, colors::purple, 60);
  EXPECT_NEAR(mb, ma, 0.1 * ma);
  // The clip holds: pink only inside its rectangle.
  EXPECT_EQ(count_near(b, {200, 150, 50, 40}, colors::pink, 10), 0);
  EXPECT_GT(count_near(b, {250, 160, 30, 20}, colors::pink, 10), 500);
}

TEST(RenderCairoCanvas, ClearDropsWhatWasDrawnBefore) {
  auto vec = canvas_of("cairo", 200, 100);
  vec->begin(colors::white);
  const std::string empty = vec->encode(FigureFormat::svg);
  draw_scene(*vec);
  const std::string full = vec->encode(FigureFormat::svg);
  vec->begin(colors::white);
  const std::string again = vec->encode(FigureFormat::svg);
  EXPECT_GT(full.size(), empty.size() + 2000);
  EXPECT_LT(again.size(), empty.size() + 200);  // not the earlier paths painted over
  const Image img = vec->render();
  EXPECT_EQ(count_near(img, {0, 0, 200, 100}, colors::white, 0), 200 * 100);
}

TEST(RenderCairoCanvas, TextIsPlacedByItsAnchorInItsOwnFont) {
  for (const char* backend : {"osmesa", "cairo"}) {
    auto c = canvas_of(backend, 240, 120);
    c->begin(colors::white);
    TextStyle ts;
    ts.height_px = 14;
    ts.h = HAlign::center;
    ts.v = VAlign::middle;
    const PixelPoint size = c->text_size("t = 31 [steps]", ts);
    EXPECT_GT(size.x, 70) << backend;
    EXPECT_GE(size.y, 14) << backend;
    EXPECT_LE(size.y, 22) << backend;
    c->text({120, 40}, "t = 31 [steps]", ts);
    TextStyle vs = ts;
    vs.vertical = true;
    const PixelPoint vsize = c->text_size("y [m]", vs);
    EXPECT_GT(vsize.y, vsize.x) << backend;
    c->text({20, 80}, "y [m]", vs);
    c->text({200, 110}, "\xff\xfe not UTF-8", ts);  // printed with '?', the picture still renders
    const Image img = c->render();
    // The ink of the horizontal text: centred on the anchor, about its measured width.
    int x0 = 240, x1 = -1, y0 = 120, y1 = -1;
    for (int y = 0; y < 65; ++y)
      for (int x = 45; x < 240; ++x)  // right of the vertical text
        if (near(img.at(x, y), colors::black, 120)) {
          x0 = std::min(x0, x);
          x1 = std::max(x1, x);
          y0 = std::min(y0, y);
          y1 = std::max(y1, y);
        }
    ASSERT_GE(x1, 0) << backend;
    EXPECT_NEAR((x0 + x1) / 2.0, 120, 4) << backend;
    EXPECT_NEAR(x1 - x0, size.x, 0.15 * size.x) << backend;
    EXPECT_NEAR(y0, 40 - 7, 3) << backend;  // the cap top: half a cap height above the anchor
    // The vertical text: taller than wide, around its anchor.
    const int ink = count_near(img,
                               {20 - static_cast<int>(vsize.x) / 2 - 2, 80 - static_cast<int>(vsize.y) / 2 - 2,
                                static_cast<int>(vsize.x) + 4, static_cast<int>(vsize.y) + 4},
                               colors::black, 120);
    EXPECT_GT(ink, 20) << backend;
  }
}

TEST(RenderCairoCanvas, OnlyTheVectorBackEndWritesSvgAndPdf) {
  auto gl = canvas_of("osmesa", 20, 20);
  auto vec = canvas_of("cairo", 20, 20);
  gl->begin();
  vec->begin();
  EXPECT_TRUE(gl->writes(FigureFormat::png));
  EXPECT_FALSE(gl->writes(FigureFormat::svg));
  EXPECT_THROW(gl->encode(FigureFormat::pdf), RenderError);
  for (FigureFormat f : {FigureFormat::png, FigureFormat::svg, FigureFormat::pdf}) EXPECT_TRUE(vec->writes(f));
  const std::string pdf = vec->encode(FigureFormat::pdf);
  EXPECT_EQ(pdf.rfind("%PDF-", 0), 0u);
  EXPECT_EQ(pdf.find("/CreationDate"), std::string::npos) << "a date would make every run's bytes differ";
  EXPECT_EQ(vec->encode(FigureFormat::png).substr(1, 3), "PNG");
  EXPECT_EQ(canvas_backend_for(FigureFormat::png), "osmesa");
  EXPECT_EQ(canvas_backend_for(FigureFormat::svg), "cairo");
  EXPECT_THROW(canvas_of("cairo", 0, 5), RenderError);
}

}  // namespace
}  // namespace amm
