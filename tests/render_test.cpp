// render/: the OSMesa canvas, the figures, PNG and video files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "core/atomic_file.h"
#include "render/axes.h"
#include "render/canvas.h"
#include "render/episode_figure.h"
#include "render/image.h"
#include "render/result_figure.h"
#include "render/video.h"

namespace amm {
namespace {

namespace fs = std::filesystem;

// Every test runs without a display, as on CI.
class NoDisplay : public ::testing::Environment {
 public:
  void SetUp() override { ::unsetenv("DISPLAY"); }
};
const auto* const kNoDisplay = ::testing::AddGlobalTestEnvironment(new NoDisplay);

bool near(Color a, Color b, int tol = 6) {
  return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}

// A fresh empty directory, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path = fs::temp_directory_path() /
           ("amm_render_test_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::vector<std::string> files() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(path)) out.push_back(e.path().filename().string());
    return out;
  }
};

// Pixels of `img` inside `r` within `tol` of colour `c`.
int count_near(const Image& img, const PixelRect& r, Color c, int tol = 6) {
  int n = 0;
  for (int y = std::max(r.y, 0); y < std::min(r.bottom(), img.height); ++y)
    for (int x = std::max(r.x, 0); x < std::min(r.right(), img.width); ++x) n += near(img.at(x, y), c, tol) ? 1 : 0;
  return n;
}

PixelRect around(PixelPoint p, int half) {
  return {static_cast<int>(std::floor(p.x)) - half, static_cast<int>(std::floor(p.y)) - half, 2 * half + 1,
          2 * half + 1};
}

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
  EXPECT_TRUE(near(img.at(56, 30), colors::red));  // inside the 10 px radius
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

TEST(RenderAxes, NiceTicks) {
  EXPECT_EQ(nice_ticks(460, 540, 6), (std::vector<double>{460, 480, 500, 520, 540}));
  EXPECT_EQ(nice_ticks(400, 600, 6), (std::vector<double>{400, 450, 500, 550, 600}));
  EXPECT_EQ(nice_ticks(0, 100, 11).size(), 11u);
  EXPECT_EQ(nice_ticks(0, 100, 11)[3], 30);
  EXPECT_EQ(format_tick(460, 20), "460");
  EXPECT_EQ(format_tick(2.5, 0.5), "2.5");
  EXPECT_EQ(format_tick(-0.0, 1), "0");
  EXPECT_EQ(nice_ceil(83), 90);
  EXPECT_EQ(nice_ceil(100), 100);
  EXPECT_EQ(nice_ceil(0), 0);
  EXPECT_TRUE(nice_ticks(5, 5, 6).empty());
}

TEST(RenderImage, PngIsWrittenAtomicallyAndReadsBack) {
  TempDir dir;
  Image img(30, 20, colors::white);
  img.set(3, 4, colors::red);
  const std::string path = (dir.path / "x.png").string();
  write_png(img, path);
  EXPECT_EQ(dir.files(), std::vector<std::string>{"x.png"});  // no temporary left
  const Image back = read_image(path);
  ASSERT_EQ(back.width, 30);
  ASSERT_EQ(back.height, 20);
  EXPECT_EQ(back.bgr, img.bgr);  // PNG is lossless
  EXPECT_THROW(write_png(img, (dir.path / "missing" / "x.png").string()), IoError);
  EXPECT_THROW(write_png(Image{}, (dir.path / "empty.png").string()), RenderError);
  EXPECT_THROW(read_image((dir.path / "none.png").string()), RenderError);
  EXPECT_EQ(dir.files(), std::vector<std::string>{"x.png"});
}

// A small episode: poles on a line, the robot moving along it.
EpisodeFigureInput line_episode(int steps) {
  EpisodeFigureInput in;
  for (int i = 0; i < 30; ++i) in.poles.push_back({480.0 + 2 * i, 500});
  for (int t = 0; t < steps; ++t) {
    in.poses.push_back({{485.0 + 2 * t, 497}, 0.0});
    in.detected.push_back({t, t + 1});
    std::vector<Vec2> rays;
    for (int k = 0; k < 36; ++k)
      rays.push_back(in.poses.back().p + Vec2{std::cos(k * M_PI / 18), std::sin(k * M_PI / 18)} * 3.0);
    in.rays.push_back(rays);
    in.hypotheses.push_back({});
  }
  return in;
}

TEST(RenderEpisodeFigure, HasTheRequestedSizeAndSkipsStepsBeyondTheEpisode) {
  auto canvas = make_canvas({64, 64});
  EpisodeFigureInput in = line_episode(10);  // steps 0..9
  EpisodeFigureDef def;
  def.frame_size = 200;
  EXPECT_EQ(episode_figure_steps(in, def), (std::vector<int>{1, 4, 6, 9}));
  Image img = render_episode_figure(in, def, canvas.get());
  EXPECT_EQ(img.width, 600);  // 3 columns
  EXPECT_EQ(img.height, 400);  // 2 rows
  def.steps = {2};
  img = render_episode_figure(in, def, canvas.get());
  EXPECT_EQ(img.width, 200);
  EXPECT_EQ(img.height, 200);
  def.steps = {10, 40};
  EXPECT_THROW(render_episode_figure(in, def, canvas.get()), RenderError);
  in.detected[3].push_back(99);
  def.steps = {1};
  EXPECT_THROW(render_episode_figure(in, def, canvas.get()), RenderError);
}

TEST(RenderEpisodeFigure, DetectedPolesRobotAndHypothesesAreWhereTheyShouldBe) {
  auto canvas = make_canvas({64, 64});
  EpisodeFigureInput in;
  in.poles = {{490, 500}, {510, 500}, {500, 520}};
  in.poses = {{{500, 490}, 0}, {{500, 495}, M_PI / 2}};
  in.detected = {{0}, {}};  // pole 0 at step 0; poles 1, 2 never
  in.hypotheses = {{}, {{{{480, 480}, 0}, 0.9}, {{{520, 480}, 0}, 0.3}}};
  EpisodeFigureDef def;
  def.steps = {1};
  def.frame_size = 400;
  def.view = EpisodeView::fixed;
  def.fixed_view = {{460, 460}, {540, 540}};
  def.show_counts = false;
  const Image img = render_episode_figure(in, def, canvas.get());
  const ViewTransform v = episode_frame_view({0, 0, 400, 400}, in, 1, def);
  // The ring around the detected pole (radius ~4.6 px) is in the detected colour; the
  // pole itself is a grey dot; undetected poles have no ring.
  EXPECT_GT(count_near(img, around(v.to_px(in.poles[0]), 6), def.detected_color, 40), 8);
  EXPECT_TRUE(near(img.at(int(v.to_px(in.poles[0]).x), int(v.to_px(in.poles[0]).y)), def.pole_color, 40));
  EXPECT_EQ(count_near(img, around(v.to_px(in.poles[1]), 6), def.detected_color, 40), 0);
  EXPECT_EQ(count_near(img, around(v.to_px(in.poles[2]), 6), def.detected_color, 40), 0);
  // The robot at step 1.
  const PixelPoint r = v.to_px(in.poses[1].p);
  EXPECT_TRUE(near(img.at(int(r.x), int(r.y)), def.robot_color, 20));
  // The hypothesis above 50% is drawn, the one below is not.
  EXPECT_GT(count_near(img, around(v.to_px({480, 480}), 8), def.hypothesis_color, 40), 5);
  EXPECT_EQ(count_near(img, around(v.to_px({520, 480}), 8), def.hypothesis_color, 40), 0);
  // Axes: the frame of the plot is black at its left edge.
  const PixelPoint corner = v.to_px({460, 500});
  EXPECT_GT(count_near(img, {int(corner.x) - 2, int(corner.y) - 2, 3, 5}, colors::black, 30), 0);
}

TEST(RenderEpisodeFigure, RaysShadeTheSweptArea) {
  auto canvas = make_canvas({64, 64});
  EpisodeFigureInput in = line_episode(3);
  EpisodeFigureDef def;
  def.steps = {2};
  def.frame_size = 300;
  def.show_trajectory = false;
  def.detected_color = colors::black;
  const ViewTransform v = episode_frame_view({0, 0, 300, 300}, in, 2, def);
  const Vec2 probe = in.poses[2].p + Vec2{0, -2.0};  // inside the 3 m fan, away from poles
  Image img = render_episode_figure(in, def, canvas.get());
  const Color without = img.at(int(v.to_px(probe).x), int(v.to_px(probe).y));
  def.show_rays = true;
  img = render_episode_figure(in, def, canvas.get());
  const Color with = img.at(int(v.to_px(probe).x), int(v.to_px(probe).y));
  EXPECT_TRUE(near(without, colors::white, 2));
  EXPECT_FALSE(near(with, colors::white, 10));
  EXPECT_GT(with.r, with.b);  // orange tint
}

TEST(RenderResultFigure, MethodLinesAreDrawnInTheirColoursInTheirPanels) {
  auto canvas = make_canvas({64, 64});
  const Color magenta{200, 0, 200}, teal{0, 170, 170};
  ResultFigureInput in;
  for (int c = 0; c < 2; ++c) {
    ResultColumn col;
    col.title = c == 0 ? "CIRCULAR" : "ROAD";
    col.view = {{400, 400}, {600, 600}};
    for (int i = 0; i < 20; ++i) col.map.push_back({500 + 40 * std::cos(i * 0.314), 500 + 40 * std::sin(i * 0.314)});
    col.target = col.map;
    MethodSeries d{"A", std::vector<double>(101, 50.0), magenta, {}, {}, false};
    col.detected.push_back(d);
    if (c == 0) col.localized.push_back({"B", std::vector<double>(101, 25.0), teal, {}, {}, false});
    else col.localized.push_back({"B", {}, teal, {}, {}, false});  // not available yet
    in.columns.push_back(col);
  }
  ResultFigureDef def;
  def.y_max = 100;
  const Image img = render_result_figure(in, def, canvas.get());
  const PixelPoint size = result_figure_size(2, def);
  ASSERT_EQ(img.width, static_cast<int>(size.x));
  ASSERT_EQ(img.height, static_cast<int>(size.y));
  EXPECT_EQ(img.width, 2 * def.column_width);
  for (int c = 0; c < 2; ++c) {
    const PixelRect env = result_panel_plot(c, 0, def), det = result_panel_plot(c, 1, def),
                    loc = result_panel_plot(c, 2, def);
    EXPECT_EQ(count_near(img, env, magenta, 30), 0);
    // The constant 50% line runs across the middle of the detected panel.
    const int mid = det.y + det.h / 2;
    EXPECT_GT(count_near(img, {det.x, mid - 2, det.w, 5}, magenta, 30), det.w / 2) << "column " << c;
    // Above it only the legend's sample (top-left corner, it hides no line there).
    EXPECT_EQ(count_near(img, {det.x + det.w / 2, det.y, det.w / 2, det.h / 4}, magenta, 30), 0);
    EXPECT_GT(count_near(img, {det.x, det.y, det.w / 4, det.h / 6}, magenta, 30), 10);
    EXPECT_EQ(count_near(img, loc, magenta, 30), 0);
    const int quarter = loc.y + loc.h * 3 / 4;
    const int teal_px = count_near(img, {loc.x, quarter - 2, loc.w, 5}, teal, 30);
    if (c == 0)
      EXPECT_GT(teal_px, loc.w / 2);
    else  // no data: no line and no legend sample
      EXPECT_EQ(count_near(img, loc, teal, 30), 0);
  }
  // The empty localization panel of column 1 says "no data" (grey text) in its middle.
  const PixelRect loc1 = result_panel_plot(1, 2, def);
  EXPECT_GT(count_near(img, {loc1.x + loc1.w / 4, loc1.y + loc1.h / 2 - 10, loc1.w / 2, 20}, colors::grey, 60), 10);
  EXPECT_THROW(render_result_figure(ResultFigureInput{}, def, canvas.get()), RenderError);
}

TEST(RenderResultFigure, BandsAreShadedAndReferenceLinesDashed) {
  auto canvas = make_canvas({64, 64});
  const Color magenta{200, 0, 200}, teal{0, 170, 170};
  ResultFigureInput in;
  for (int c = 0; c < 2; ++c) {
    ResultColumn col;
    col.title = c == 0 ? "SOLID" : "DASHED";
    col.map = {{500, 500}, {510, 500}};
    MethodSeries d{"A", std::vector<double>(101, 50.0), magenta, {}, {}, false};
    if (c == 0) {  // a band from 30 to 70 around the 50 % line
      d.lo.assign(101, 30.0);
      d.hi.assign(101, 70.0);
    }
    col.detected.push_back(d);
    MethodSeries l{"B", std::vector<double>(101, 25.0), teal, {}, {}, false};
    l.dashed = c == 1;
    col.localized.push_back(l);
    in.columns.push_back(col);
  }
  ResultFigureDef def;
  def.y_max = 100;
  const Image img = render_result_figure(in, def, canvas.get());
  // The band: 20 % magenta over white, between the line and the band's edges, right half
  // (away from the legend); nothing of it in the column without a band.
  const Color tint{244, 204, 244};
  for (int c = 0; c < 2; ++c) {
    const PixelRect det = result_panel_plot(c, 1, def);
    const PixelRect strip{det.x + det.w / 2, det.y + det.h * 40 / 100 - 3, det.w / 2 - 4, 6};  // around 60 %
    const int shaded = count_near(img, strip, tint, 12);
    if (c == 0) {
      EXPECT_GT(shaded, strip.w * 4) << "the band is shaded";
    } else {
      EXPECT_EQ(shaded, 0) << "no band, no shade";
    }
  }
  // The dashed line covers about half of the width the solid one does.
  const auto teal_at_quarter = [&](int c) {
    const PixelRect loc = result_panel_plot(c, 2, def);
    const int quarter = loc.y + loc.h * 3 / 4;
    return count_near(img, {loc.x, quarter - 2, loc.w, 5}, teal, 30);
  };
  const int solid = teal_at_quarter(0), dashed = teal_at_quarter(1);
  EXPECT_GT(solid, 0);
  EXPECT_GT(dashed, solid * 3 / 10);
  EXPECT_LT(dashed, solid * 7 / 10);
}

TEST(RenderVideo, EpisodeVideoHasOneFramePerStep) {
  TempDir dir;
  auto canvas = make_canvas({64, 64});
  const EpisodeFigureInput in = line_episode(6);
  VideoDef def;
  def.frame_size = 160;
  const VideoResult r = write_episode_video((dir.path / "ep.mp4").string(), in, def, canvas.get());
  EXPECT_EQ(r.frames, 6);
  EXPECT_EQ(r.width, 160);
  EXPECT_FALSE(r.fourcc.empty());
  EXPECT_EQ(fs::path(r.path).parent_path(), dir.path);
  const VideoInfo info = read_video_info(r.path);
  EXPECT_EQ(info.frames, 6);
  EXPECT_EQ(info.width, 160);
  EXPECT_EQ(info.height, 160);
  EXPECT_EQ(dir.files(), std::vector<std::string>{fs::path(r.path).filename().string()});
}

TEST(RenderVideo, FallsBackToTheNextCodecAndSaysSo) {
  TempDir dir;
  VideoWriter w((dir.path / "v.mp4").string(), 32, 32, 5, {{"ZZZZ", "mp4"}, {"MJPG", "avi"}});
  EXPECT_EQ(w.fourcc(), "MJPG");
  Image frame(32, 32, colors::red);
  for (int i = 0; i < 3; ++i) w.write(frame);
  EXPECT_THROW(w.write(Image(16, 16)), RenderError);
  const VideoResult r = w.finish();
  EXPECT_TRUE(r.fallback);
  EXPECT_EQ(r.failed, std::vector<std::string>{"ZZZZ/.mp4"});
  EXPECT_EQ(fs::path(r.path).extension(), ".avi");
  EXPECT_EQ(read_video_info(r.path).frames, 3);
  EXPECT_EQ(dir.files(), std::vector<std::string>{"v.avi"});
}

TEST(RenderVideo, UnfinishedVideoLeavesNoFile) {
  TempDir dir;
  {
    VideoWriter w((dir.path / "v.mp4").string(), 32, 32, 5, {{"MJPG", "avi"}});
    w.write(Image(32, 32, colors::blue));
  }
  EXPECT_TRUE(dir.files().empty());
  EXPECT_THROW(VideoWriter((dir.path / "v.mp4").string(), 32, 32, 5, {{"ZZZZ", "mp4"}}), RenderError);
  EXPECT_TRUE(dir.files().empty());
}

}  // namespace
}  // namespace amm
