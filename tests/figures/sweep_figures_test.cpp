// figures/sweep_figures.h: the sweep figure's x axis and series from a sweep's results.
#include "figures/sweep_figures.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/text.h"

using namespace amm;

namespace {

using Overrides = std::vector<std::vector<std::string>>;

MethodCurve curve(const std::string& layout, const std::string& method, double detected, double localized) {
  MethodCurve c;
  c.layout = layout;
  c.method = method;
  c.detected_pct = {0, detected};
  c.detected_lo = {0, detected - 5};
  c.detected_hi = {0, detected + 5};
  c.localization_pct = {0, localized};
  c.localization_lo = {0, localized - 2};
  c.localization_hi = {0, localized + 2};
  return c;
}

}  // namespace

TEST(SweepFigures, OneNumberPerPointPlacesThePointsAtTheirValues) {
  const Overrides o{{"a=0.1", "b=0.1"}, {"a=0.3", "b=0.3"}, {"a=0.5", "b=0.5"}};
  const SweepFigureInput in = sweep_figure_input(o, {});
  EXPECT_EQ(in.x, (std::vector<double>{0.1, 0.3, 0.5}));
  EXPECT_EQ(in.x_labels, (std::vector<std::string>{"0.1", "0.3", "0.5"}));
  EXPECT_EQ(sweep_figure_def("s", o, {}).x_label, "a = b");
}

// Values crowded at one end stand at their logarithms, labelled by the values.
TEST(SweepFigures, CrowdedPositiveValuesMakeTheAxisLogarithmic) {
  const Overrides o{{"vpr.classes=10"}, {"vpr.classes=50"}, {"vpr.classes=200"}, {"vpr.classes=1000"}};
  const SweepFigureInput in = sweep_figure_input(o, {});
  ASSERT_EQ(in.x.size(), 4u);
  EXPECT_DOUBLE_EQ(in.x[0], 1.0);
  EXPECT_DOUBLE_EQ(in.x[3], 3.0);
  EXPECT_NEAR(in.x[1], std::log10(50.0), 1e-12);
  EXPECT_EQ(in.x_labels, (std::vector<std::string>{"10", "50", "200", "1000"}));
  EXPECT_EQ(sweep_figure_def("s", o, {}).x_label, "vpr.classes (log scale)");
  // Spread values stay linear (the smallest gap 1.5 of a span of 9), as do two points
  // and values at or below 0.
  for (const Overrides& linear : {Overrides{{"c=1"}, {"c=2.5"}, {"c=5"}, {"c=10"}}, Overrides{{"c=1"}, {"c=1000"}},
                                  Overrides{{"c=0"}, {"c=1"}, {"c=100"}}}) {
    const SweepFigureInput l = sweep_figure_input(linear, {});
    EXPECT_EQ(l.x.back(), *parse_double(linear.back()[0].substr(2)));
    EXPECT_EQ(sweep_figure_def("s", linear, {}).x_label, "c");
  }
}

TEST(SweepFigures, OtherwiseThePointsStandInOrder) {
  // Not increasing: in order, labelled by the value.
  SweepFigureInput in = sweep_figure_input({{"a=2"}, {"a=1"}}, {});
  EXPECT_EQ(in.x, (std::vector<double>{0, 1}));
  EXPECT_EQ(in.x_labels, (std::vector<std::string>{"2", "1"}));
  EXPECT_EQ(sweep_figure_def("s", {{"a=2"}, {"a=1"}}, {}).x_label, "a");
  // A grid point: two values.
  const Overrides grid{{"a=1", "b=0"}, {"a=1", "b=2"}};
  in = sweep_figure_input(grid, {});
  EXPECT_EQ(in.x_labels, (std::vector<std::string>{"1, 0", "1, 2"}));
  EXPECT_EQ(sweep_figure_def("s", grid, {}).x_label, "a, b");
  // Points that set different keys, or a string value.
  in = sweep_figure_input({{"a=1"}, {"b=2"}}, {});
  EXPECT_EQ(in.x_labels, (std::vector<std::string>{"point 0", "point 1"}));
  EXPECT_EQ(sweep_figure_def("s", {{"a=1"}, {"b=2"}}, {}).x_label, "sweep point");
  in = sweep_figure_input({{"m=[random]"}, {"m=[forward]"}}, {});
  EXPECT_EQ(in.x_labels, (std::vector<std::string>{"[random]", "[forward]"}));
}

TEST(SweepFigures, SeriesAreEachMethodsFinalValuesWithTheirIntervals) {
  std::vector<ExperimentResult> results(2);
  results[0].seeds = results[1].seeds = {1, 2};
  results[0].curves = {curve("circular", "random", 20, 60), curve("circular", "forward", 70, 90)};
  results[1].curves = {curve("circular", "random", 25, 65)};  // forward not run at point 1
  const SweepFigureInput in = sweep_figure_input({{"k=1"}, {"k=2"}}, results);
  ASSERT_EQ(in.columns.size(), 1u);
  EXPECT_EQ(in.columns[0].title, "CIRCULAR");
  ASSERT_EQ(in.columns[0].top.size(), 2u);
  const SweepSeries& random = in.columns[0].top[0];
  EXPECT_EQ(random.values, (std::vector<double>{20, 25}));
  EXPECT_EQ(random.lo, (std::vector<double>{15, 20}));
  EXPECT_EQ(random.hi, (std::vector<double>{25, 30}));
  EXPECT_FALSE(random.dashed);
  const SweepSeries& forward = in.columns[0].bottom[1];
  EXPECT_EQ(forward.values[0], 90);
  EXPECT_TRUE(std::isnan(forward.values[1]));
  EXPECT_TRUE(forward.dashed);  // a reference policy
  // One replicate: no bars, and the title says so.
  results[1].seeds = {1};
  EXPECT_TRUE(sweep_figure_input({{"k=1"}, {"k=2"}}, results).columns[0].top[0].lo.empty());
  EXPECT_NE(sweep_figure_def("s", {{"k=1"}, {"k=2"}}, results).caption.find("n = 1, no interval"), std::string::npos);
}
