// render/result_figure.h: the result figure (Fig. 5 style).
#include "render/result_figure.h"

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

const Color magenta{200, 0, 200}, teal{0, 170, 170};

// A method's series at `value` % over steps 0..100.
MethodSeries flat_series(const char* name, double value, Color color) {
  return {name, std::vector<double>(101, value), color, {}, {}, false};
}

// Column c (0 or 1) of a two-column figure, titled `first` or `second`.
ResultColumn titled_column(int c, const char* first, const char* second) {
  ResultColumn col;
  col.title = c == 0 ? first : second;
  return col;
}

// The figure of `in` with a 0..100 % axis; `def` receives its layout.
Image draw_percent(const ResultFigureInput& in, ResultFigureDef& def) {
  auto canvas = make_canvas({64, 64});
  def.y_max = 100;
  return render_result_figure(in, def, canvas.get());
}

TEST(RenderResultFigure, MethodLinesAreDrawnInTheirColoursInTheirPanels) {
  ResultFigureInput in;
  for (int c = 0; c < 2; ++c) {
    ResultColumn col = titled_column(c, "CIRCULAR", "ROAD");
    col.view = {{400, 400}, {600, 600}};
    for (int i = 0; i < 20; ++i) col.map.push_back({500 + 40 * std::cos(i * 0.314), 500 + 40 * std::sin(i * 0.314)});
    col.target = col.map;
    col.detected.push_back(flat_series("A", 50, magenta));
    if (c == 0)
      col.localized.push_back(flat_series("B", 25, teal));
    else
      col.localized.push_back({"B", {}, teal, {}, {}, false});  // not available yet
    in.columns.push_back(col);
  }
  ResultFigureDef def;
  const Image img = draw_percent(in, def);
  const PixelPoint size = result_figure_size(in, def);
  ASSERT_EQ(img.width, static_cast<int>(size.x));
  ASSERT_EQ(img.height, static_cast<int>(size.y));
  EXPECT_EQ(img.width, 2 * def.column_width);
  // The legend is below the panels: each method's line sample once, there and nowhere
  // inside a panel but its own lines.
  const int below = result_panel_plot(0, 2, def).bottom() + 40;
  ASSERT_GT(img.height, below + 20);
  const PixelRect footer{0, below, img.width, img.height - below};
  EXPECT_GT(count_near(img, footer, magenta, 30), 10);
  EXPECT_GT(count_near(img, footer, teal, 30), 10);
  for (int c = 0; c < 2; ++c) {
    const PixelRect env = result_panel_plot(c, 0, def), det = result_panel_plot(c, 1, def),
                    loc = result_panel_plot(c, 2, def);
    EXPECT_EQ(count_near(img, env, magenta, 30), 0);
    // The constant 50% line runs across the middle of the detected panel.
    const int mid = det.y + det.h / 2;
    EXPECT_GT(count_near(img, {det.x, mid - 2, det.w, 5}, magenta, 30), det.w / 2) << "column " << c;
    // Above it nothing: no legend inside the panels.
    EXPECT_EQ(count_near(img, {det.x, det.y, det.w, det.h / 3}, magenta, 30), 0);
    EXPECT_EQ(count_near(img, loc, magenta, 30), 0);
    const int quarter = loc.y + loc.h * 3 / 4;
    const int teal_px = count_near(img, {loc.x, quarter - 2, loc.w, 5}, teal, 30);
    if (c == 0)
      EXPECT_GT(teal_px, loc.w / 2);
    else  // no data: no line
      EXPECT_EQ(count_near(img, loc, teal, 30), 0);
  }
  // The empty localization panel of column 1 says "no data" (grey text) in its middle.
  const PixelRect loc1 = result_panel_plot(1, 2, def);
  EXPECT_GT(count_near(img, {loc1.x + loc1.w / 4, loc1.y + loc1.h / 2 - 10, loc1.w / 2, 20}, colors::grey, 60), 10);
  EXPECT_THROW(draw_percent(ResultFigureInput{}, def), RenderError);
}

TEST(RenderResultFigure, LayoutLineIsDrawnUnderThePolesAndStandsForThePolesOnIt) {
  ResultFigureInput in;
  ResultColumn col;
  col.title = "ROAD";
  col.view = {{400, 400}, {600, 600}};
  for (int i = 0; i <= 200; ++i) col.map.push_back({400.0 + i, 500});  // on the line
  col.map.push_back({500, 550});                                       // off it
  col.target = col.map;
  col.geometry = {{0, 500}, {1000, 500}};
  col.geometry_hide_m = 0.05;
  col.geometry_label = "Road line";
  col.detected.push_back(flat_series("A", 50, magenta));
  col.localized.push_back(flat_series("A", 50, magenta));
  in.columns.push_back(col);
  ResultFigureDef def;
  def.y_max = 100;
  auto canvas = make_canvas({64, 64});
  const Image img = render_result_figure(in, def, canvas.get());
  const PixelRect env = result_panel_plot(0, 0, def);
  const ViewTransform v(col.view, env, true);
  // On the line: the thin grey line, no red ring; off it: the pole's ring.
  const PixelPoint on = v.to_px({450, 500}), off = v.to_px({500, 550});
  EXPECT_EQ(count_near(img, around(on, 6), def.target_color, 40), 0);
  EXPECT_GT(count_near(img, around(on, 3), def.geometry_color, 25), 2);
  EXPECT_GT(count_near(img, around(off, 6), def.target_color, 40), 4);
  // Thin: at most 3 px of line colour across it.
  EXPECT_LE(count_near(img, {static_cast<int>(on.x), static_cast<int>(on.y) - 6, 1, 13}, def.geometry_color, 40), 3);
  // Named in the legend below the panels.
  const int below = result_panel_plot(0, 2, def).bottom() + 40;
  EXPECT_GT(count_near(img, {0, below, img.width, img.height - below}, def.geometry_color, 25), 5);
}

TEST(RenderResultFigure, BandsAreShadedAndReferenceLinesDashed) {
  ResultFigureInput in;
  for (int c = 0; c < 2; ++c) {
    ResultColumn col = titled_column(c, "SOLID", "DASHED");
    col.map = {{500, 500}, {510, 500}};
    MethodSeries d = flat_series("A", 50, magenta);
    if (c == 0) {  // a band from 30 to 70 around the 50 % line
      d.lo.assign(101, 30.0);
      d.hi.assign(101, 70.0);
    }
    col.detected.push_back(d);
    MethodSeries l = flat_series("B", 25, teal);
    l.dashed = c == 1;
    col.localized.push_back(l);
    in.columns.push_back(col);
  }
  ResultFigureDef def;
  const Image img = draw_percent(in, def);
  // The band: magenta at def.band_alpha over white, between the line and the band's
  // edges; nothing of it in the column without a band.
  const auto over_white = [&](std::uint8_t v) {
    return static_cast<std::uint8_t>(std::lround(255 - (255 - v) * def.band_alpha));
  };
  const Color tint{over_white(magenta.r), over_white(magenta.g), over_white(magenta.b)};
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

}  // namespace
}  // namespace amm
