// render/sweep_figure.h: a metric with its interval against the swept value.
#include "render/sweep_figure.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "tests/support/render_support.h"

namespace amm {
namespace {

using namespace amm::test;

const Color magenta{200, 0, 200}, teal{0, 170, 170};

SweepFigureInput one_column(std::vector<double> values, std::vector<double> lo, std::vector<double> hi) {
  SweepFigureInput in;
  in.x = {1, 2, 3};
  in.x_labels = {"1", "2", "3"};
  SweepColumn col;
  col.title = "CIRCULAR";
  col.top.push_back({"A", values, lo, hi, magenta, false});
  col.bottom.push_back({"A", values, lo, hi, magenta, false});
  col.top.push_back({"B", {95, 95, 95}, {}, {}, teal, true});  // the y axis to 100 in every test
  in.columns.push_back(col);
  return in;
}

// Magenta, however pale the antialiasing of a 1.3 px bar leaves it (grey text is not).
bool magenta_ish(Color c) { return c.r > c.g + 50 && c.b > c.g + 50; }

// The first and last rows in [y0, y1) with a magenta pixel (first > last when none).
std::pair<int, int> magenta_rows(const Image& img, int y0, int y1) {
  int first = img.height, last = -1;
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < img.width; ++x)
      if (magenta_ish(img.at(x, y))) {
        first = std::min(first, y);
        last = std::max(last, y);
      }
  return {first, last};
}

Image draw(const SweepFigureInput& in, const SweepFigureDef& def = {}) {
  auto canvas = make_canvas({64, 64});
  draw_sweep_figure(*canvas, in, def);
  return canvas->render();
}

TEST(SweepFigure, SizeDependsOnCountsNotOnTheBackEnd) {
  const SweepFigureInput in = one_column({20, 50, 80}, {}, {});
  SweepFigureDef def;
  def.caption = "a caption that is long enough to need more than one line at this width, surely, yes";
  const PixelPoint size = sweep_figure_size(in, def);
  EXPECT_EQ(size.x, 400);
  for (const char* backend : {"osmesa", "cairo"}) {
    CanvasDef cd;
    cd.backend = backend;
    auto canvas = make_canvas(cd);
    draw_sweep_figure(*canvas, in, def);
    EXPECT_EQ(canvas->width(), static_cast<int>(size.x)) << backend;
    EXPECT_EQ(canvas->height(), static_cast<int>(size.y)) << backend;
  }
  SweepFigureInput two = in;
  two.columns.push_back(in.columns[0]);
  EXPECT_EQ(sweep_figure_size(two, def).x, 800);
}

// The points' markers stand where the values are, the bars reach lo and hi, and points
// without a value are left out.
TEST(SweepFigure, MarkersAndBarsStandAtTheirValues) {
  const SweepFigureInput in = one_column({20, 50, 80}, {10, 40, 70}, {30, 60, 90});
  const Image img = draw(in);
  // The top panel's plot: its magenta pixels span from the lowest bar end to the highest.
  // The top panel's rows: below the title row (no figure title here), one plot high.
  const SweepFigureDef def;
  const int y0 = def.title_height, y1 = def.title_height + def.plot_height - 45;  // above the x tick labels
  const auto [top_y, bottom_y] = magenta_rows(img, y0, y1);
  ASSERT_LT(top_y, bottom_y);
  // On the same 0..100 axis the bars span 80 units, the markers alone 60.
  const SweepFigureInput no_bars = one_column({20, 50, 80}, {}, {});
  const Image plain = draw(no_bars);
  const auto [plain_top, plain_bottom] = magenta_rows(plain, y0, y1);
  EXPECT_NEAR(static_cast<double>(bottom_y - top_y) / (plain_bottom - plain_top), 80.0 / 60.0, 0.12)
      << "bars " << top_y << ".." << bottom_y << ", markers " << plain_top << ".." << plain_bottom;
  // A missing value: fewer magenta pixels, still a figure.
  const SweepFigureInput gap = one_column({20, NAN, 80}, {}, {});
  const Image g = draw(gap);
  EXPECT_LT(count_near(g, {0, y0, g.width, y1 - y0}, magenta, 40),
            count_near(plain, {0, y0, plain.width, y1 - y0}, magenta, 40));
  EXPECT_GT(count_near(g, {0, y0, g.width, y1 - y0}, magenta, 40), 0);
  EXPECT_GT(count_near(plain, {0, 0, plain.width, plain.height}, teal, 40), 0);  // the dashed reference
}

TEST(SweepFigure, BadInputIsARenderError) {
  auto canvas = make_canvas({64, 64});
  SweepFigureInput none;
  EXPECT_THROW(draw_sweep_figure(*canvas, none), RenderError);
  SweepFigureInput in = one_column({1, 2, 3}, {}, {});
  in.x_labels.pop_back();
  EXPECT_THROW(draw_sweep_figure(*canvas, in), RenderError);
  in = one_column({1, 2}, {}, {});
  EXPECT_THROW(draw_sweep_figure(*canvas, in), RenderError);
  in = one_column({1, 2, 3}, {}, {});
  in.x.clear();
  in.x_labels.clear();
  EXPECT_THROW(draw_sweep_figure(*canvas, in), RenderError);
}

}  // namespace
}  // namespace amm
