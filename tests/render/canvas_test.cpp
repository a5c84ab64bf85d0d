// render/canvas.h: the OSMesa canvas without a display.
#include "render/canvas.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "core/atomic_file.h"
#include "tests/support/render_support.h"

namespace amm {
namespace {

using namespace amm::test;

TEST(RenderCanvas, RendersWithoutADisplay) {
  ASSERT_EQ(std::getenv("DISPLAY"), nullptr);
  auto canvas = make_canvas({64, 48});
  EXPECT_NE(canvas->backend_name().find("osmesa"), std::string::npos) << canvas->backend_name();
  canvas->begin(colors::white);
  const Image img = canvas->render();
  ASSERT_EQ(img.width, 64);
  ASSERT_EQ(img.height, 48);
  ASSERT_EQ(img.bgr.size(), 64u * 48u * 3u);
  EXPECT_EQ(count_near(img, {0, 0, 64, 48}, colors::white, 0), 64 * 48);
}

TEST(RenderCanvas, UnknownBackendAndBadSizeAreErrors) {
  CanvasDef d;
  d.backend = "vulkan";
  EXPECT_THROW(make_canvas(d), RenderError);
  EXPECT_THROW(make_canvas({0, 10}), RenderError);
  auto canvas = make_canvas({8, 8});
  EXPECT_THROW(canvas->resize(-1, 5), RenderError);
}

TEST(RenderCanvas, FilledCircleAppearsAtItsWorldPosition) {
  auto canvas = make_canvas({200, 100});
  canvas->begin(colors::white);
  // 20 m x 10 m onto 200 x 100 px: 10 px per metre, world y up.
  canvas->set_view({{100, 200}, {120, 210}}, {0, 0, 200, 100});
  const PixelPoint c = canvas->to_px({105, 207});
  EXPECT_NEAR(c.x, 50, 1e-3);
  EXPECT_NEAR(c.y, 30, 1e-3);  // 3 m below the top edge
  canvas->fill_circle_m({105, 207}, 1.0, colors::red);
  const Image img = canvas->render();
  EXPECT_TRUE(near(img.at(50, 30), colors::red));
  EXPECT_TRUE(near(img.at(56, 30), colors::red));    // inside the 10 px radius
  EXPECT_TRUE(near(img.at(50, 42), colors::white));  // outside
  EXPECT_TRUE(near(img.at(150, 50), colors::white));
  EXPECT_TRUE(near(img.at(50, 70), colors::white));  // the mirror image of the disc
  // The disc covers about pi r^2 pixels.
  const int n = count_near(img, {0, 0, 200, 100}, colors::red, 60);
  EXPECT_NEAR(n, M_PI * 100, 30);
}

TEST(RenderCanvas, RowsAreNotFlipped) {
  auto canvas = make_canvas({80, 80});
  canvas->begin(colors::white);
  canvas->set_view({{0, 0}, {8, 8}}, {0, 0, 80, 80});
  const Vec2 top[] = {{0, 7}, {8, 7}, {8, 8}, {0, 8}};  // the top metre of the world
  canvas->fill_polygon(top, colors::blue);
  canvas->fill_rect_px({0, 70, 10, 10}, colors::green);  // pixel rows 70..79: the bottom
  const Image img = canvas->render();
  EXPECT_TRUE(near(img.at(40, 3), colors::blue));
  EXPECT_TRUE(near(img.at(40, 76), colors::white));
  EXPECT_TRUE(near(img.at(5, 75), colors::green));
  EXPECT_TRUE(near(img.at(5, 4), colors::blue));
}

TEST(RenderCanvas, AlphaBlendingMixesColours) {
  auto canvas = make_canvas({40, 40});
  canvas->begin(colors::white);
  canvas->fill_rect_px({0, 0, 40, 40}, {255, 0, 0});
  canvas->fill_rect_px({0, 0, 20, 40}, Color{0, 0, 255}.with_alpha(0.5));
  const Image img = canvas->render();
  EXPECT_TRUE(near(img.at(10, 20), {128, 0, 128}, 4)) << int(img.at(10, 20).r) << "," << int(img.at(10, 20).b);
  EXPECT_TRUE(near(img.at(30, 20), {255, 0, 0}, 0));
}

TEST(RenderCanvas, ClipRestrictsDrawing) {
  auto canvas = make_canvas({50, 50});
  canvas->begin(colors::white);
  canvas->set_clip(PixelRect{10, 10, 10, 10});
  canvas->fill_rect_px({0, 0, 50, 50}, colors::black);
  canvas->set_clip(std::nullopt);
  const Image img = canvas->render();
  EXPECT_EQ(count_near(img, {0, 0, 50, 50}, colors::black, 0), 100);
  EXPECT_TRUE(near(img.at(15, 15), colors::black, 0));
  EXPECT_TRUE(near(img.at(25, 15), colors::white, 0));
}

TEST(RenderCanvas, ConcavePolygonKeepsItsNotch) {
  auto canvas = make_canvas({100, 100});
  canvas->begin(colors::white);
  canvas->set_view({{0, 0}, {10, 10}}, {0, 0, 100, 100});
  const Vec2 l_shape[] = {{1, 1}, {9, 1}, {9, 4}, {4, 4}, {4, 9}, {1, 9}};
  canvas->fill_polygon(l_shape, colors::green);
  const Image img = canvas->render();
  EXPECT_TRUE(near(img.at(80, 80), colors::green));  // world (8, 2)
  EXPECT_TRUE(near(img.at(20, 20), colors::green));  // world (2, 8)
  EXPECT_TRUE(near(img.at(70, 30), colors::white));  // world (7, 7): the notch
}

TEST(RenderCanvas, TextIsDrawnOverShapesOnRender) {
  auto canvas = make_canvas({120, 40});
  canvas->begin(colors::white);
  TextStyle ts;
  ts.height_px = 14;
  canvas->text({10, 30}, "t=31", ts);
  const Image bare = canvas->read_pixels();  // text is not part of the GL pixels
  EXPECT_EQ(count_near(bare, {0, 0, 120, 40}, colors::black, 60), 0);
  const Image img = canvas->render();
  const int dark = count_near(img, {8, 12, 60, 22}, colors::black, 100);
  EXPECT_GT(dark, 20);
  EXPECT_EQ(count_near(img, {80, 0, 40, 40}, colors::black, 100), 0);
  const PixelPoint sz = canvas->text_size("t=31", ts);
  EXPECT_GT(sz.x, 25);
  EXPECT_GE(sz.y, 14);
}

TEST(RenderCanvas, ContextsCanBeCreatedOneAfterAnotherAndInterleaved) {
  for (int i = 0; i < 3; ++i) {
    auto c = make_canvas({16, 16});
    c->begin({static_cast<std::uint8_t>(40 * i), 0, 0});
    EXPECT_TRUE(near(c->render().at(8, 8), {static_cast<std::uint8_t>(40 * i), 0, 0}, 0));
  }
  auto a = make_canvas({16, 16});
  auto b = make_canvas({32, 8});
  a->begin(colors::red);
  b->begin(colors::blue);
  a->fill_rect_px({0, 0, 4, 4}, colors::green);
  b->fill_rect_px({0, 0, 4, 4}, colors::black);
  const Image ia = a->render(), ib = b->render();
  EXPECT_TRUE(near(ia.at(10, 10), colors::red, 0));
  EXPECT_TRUE(near(ia.at(1, 1), colors::green, 0));
  EXPECT_TRUE(near(ib.at(20, 5), colors::blue, 0));
  EXPECT_TRUE(near(ib.at(1, 1), colors::black, 0));
  a->resize(24, 20);
  a->begin(colors::white);
  const Image ra = a->render();
  EXPECT_EQ(ra.width, 24);
  EXPECT_EQ(ra.height, 20);
  EXPECT_TRUE(near(ra.at(23, 19), colors::white, 0));
}

TEST(RenderCanvas, CanvasesWorkInSeveralThreadsAtOnce) {
  auto work = [](Color c, bool* ok) {
    auto canvas = make_canvas({64, 64});
    *ok = true;
    for (int i = 0; i < 10; ++i) {
      canvas->begin(colors::white);
      canvas->fill_circle_px(PixelPoint{32, 32}, 20, c);
      const Image img = canvas->render();
      *ok = *ok && near(img.at(32, 32), c) && near(img.at(2, 2), colors::white);
    }
  };
  bool ok1 = false, ok2 = false;
  std::thread t1(work, colors::red, &ok1), t2(work, colors::blue, &ok2);
  t1.join();
  t2.join();
  EXPECT_TRUE(ok1);
  EXPECT_TRUE(ok2);
}

}  // namespace
}  // namespace amm
