#include "sim/layout.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "sim/environment.h"
#include "tests/support/scenes.h"

using namespace amm;
using namespace amm::test;

namespace {
LayoutDef layout(LayoutType t) {
  LayoutDef d;
  d.type = t;
  d.name = layout_type_name(t);
  return d;
}
}  // namespace

TEST(Layout, CircularRadiusCountAndOnePolePerSector) {
  Rng rng(1);
  const LayoutDef d = layout(LayoutType::Circular);
  const PoleMap m = make_prototype(d, rng);
  ASSERT_EQ(m.size(), 100u);
  for (std::size_t i = 0; i < m.size(); ++i) {
    const Vec2 v = m.poles[i].pos() - d.center;
    EXPECT_NEAR(v.norm(), 40.0, 1e-3);
    double a = std::atan2(v.y, v.x);
    if (a < 0) a += 2 * M_PI;
    const double sector = 2 * M_PI / 100;
    EXPECT_GE(a, i * sector - 1e-5);
    EXPECT_LT(a, (i + 1) * sector + 1e-5);
  }
}

TEST(Layout, RoadSpacingStatistics) {
  Rng rng(2);
  const LayoutDef d = layout(LayoutType::Road);
  const PoleMap m = make_prototype(d, rng);
  // Mean increment 0.5 m over 1,000 m: about 2,000 poles.
  EXPECT_NEAR(static_cast<double>(m.size()), 2000.0, 150.0);
  EXPECT_FLOAT_EQ(m.poles.front().x, 0.0f);
  double sum = 0, max_gap = 0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    EXPECT_FLOAT_EQ(m.poles[i].y, 500.0f);
    EXPECT_LE(m.poles[i].x, 1000.0f);
    if (i) {
      const double gap = m.poles[i].x - m.poles[i - 1].x;
      EXPECT_GE(gap, 0.0);
      EXPECT_LT(gap, 1.0 + 1e-4);
      sum += gap;
      max_gap = std::max(max_gap, gap);
    }
  }
  EXPECT_NEAR(sum / (m.size() - 1), 0.5, 0.03);
  EXPECT_GT(max_gap, 0.95);
  EXPECT_GT(m.poles.back().x, 998.0f);
}

TEST(Layout, RectangularPerimeter) {
  Rng rng(3);
  const LayoutDef d = layout(LayoutType::Rectangular);
  const PoleMap m = make_prototype(d, rng);
  EXPECT_NEAR(static_cast<double>(m.size()), 1600.0, 130.0);
  int sides[4] = {0, 0, 0, 0};
  for (const Pole& p : m.poles) {
    const bool on_x = std::fabs(p.x - 400) < 1e-3 || std::fabs(p.x - 600) < 1e-3;
    const bool on_y = std::fabs(p.y - 400) < 1e-3 || std::fabs(p.y - 600) < 1e-3;
    ASSERT_TRUE(on_x || on_y) << p.x << "," << p.y;
    ASSERT_GE(p.x, 400 - 1e-3);
    ASSERT_LE(p.x, 600 + 1e-3);
    ASSERT_GE(p.y, 400 - 1e-3);
    ASSERT_LE(p.y, 600 + 1e-3);
    if (std::fabs(p.y - 400) < 1e-3) sides[0]++;
    if (std::fabs(p.x - 600) < 1e-3) sides[1]++;
    if (std::fabs(p.y - 600) < 1e-3) sides[2]++;
    if (std::fabs(p.x - 400) < 1e-3) sides[3]++;
  }
  for (int s : sides) EXPECT_NEAR(s, 400, 60);
}

TEST(Layout, SameSeedSameBytes) {
  for (LayoutType t : kGeneratedLayouts) {
    Rng a(5), b(5), c(6);
    EXPECT_EQ(make_prototype(layout(t), a).hash(), make_prototype(layout(t), b).hash());
    EXPECT_NE(make_prototype(layout(t), a).hash(), make_prototype(layout(t), c).hash());
  }
}

TEST(PoleCsv, HeaderOptionalCommentsAndErrors) {
  EXPECT_EQ(parse_pole_csv("x,y\n1,2\n3.5,-4\n", "t").size(), 2u);
  EXPECT_EQ(parse_pole_csv("1,2\n\n# note\n3,4\n", "t").size(), 2u);
  try {
    parse_pole_csv("x,y\n1,2\n3,abc\n", "map.csv");
    FAIL();
  } catch (const LayoutError& e) {
    EXPECT_NE(std::string(e.what()).find("map.csv:3:"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_pole_csv("1\n", "t"), LayoutError);
  EXPECT_THROW(parse_pole_csv("x,y\n", "t"), LayoutError);
  EXPECT_THROW(parse_pole_csv("1,2\nx,y\n", "t"), LayoutError);  // a header only first
  EXPECT_THROW(read_pole_csv("/nonexistent/poles.csv"), IoError);
}

TEST(PoleCsv, RealNcltMap) {
  const std::string path = std::string(AMM_POLE_MAPS_DIR) + "/nclt.csv";  // shipped (data/README.md)
  LayoutDef d = layout(LayoutType::File);
  d.file = path;
  Rng rng(1);
  const PoleMap m = make_prototype(d, rng);
  EXPECT_EQ(m.size(), 1205u);
  EXPECT_FLOAT_EQ(m.poles[0].x, 8.080f);
  EXPECT_FLOAT_EQ(m.poles[0].y, -1.790f);
}

// The two KITTI maps shipped beside it: their pole counts and first poles, as converted
// from the source (data/README.md); every pole is finite and no two coincide.
TEST(PoleCsv, RealKittiMaps) {
  struct Expect {
    const char* file;
    std::size_t poles;
    float x, y;
  };
  for (const Expect& e : {Expect{"kitti09.csv", 382, 25.180f, 2.683f}, Expect{"kitti10.csv", 194, 9.560f, 0.967f}}) {
    SCOPED_TRACE(e.file);
    LayoutDef d = layout(LayoutType::File);
    d.file = std::string(AMM_POLE_MAPS_DIR) + "/" + e.file;
    Rng rng(1);
    const PoleMap m = make_prototype(d, rng);
    ASSERT_EQ(m.size(), e.poles);
    EXPECT_FLOAT_EQ(m.poles[0].x, e.x);
    EXPECT_FLOAT_EQ(m.poles[0].y, e.y);
    double closest = 1e9;
    for (std::size_t i = 0; i < m.size(); ++i)
      for (std::size_t j = i + 1; j < m.size(); ++j)
        closest = std::min(closest,
                           static_cast<double>(std::hypot(m.poles[i].x - m.poles[j].x, m.poles[i].y - m.poles[j].y)));
    EXPECT_GT(closest, 1.0);  // measured: 1.30 m (kitti09), 1.22 m (kitti10)
  }
}

TEST(DomainShift, TrainEnvironmentCountsAndRegion) {
  Rng rng(1);
  const PoleMap proto = make_prototype(layout(LayoutType::Circular), rng);
  DomainShiftDef def;
  const EnvironmentSet set(proto, def, 99, 10.0);
  const Box region = set.appearance_region();
  EXPECT_NEAR(region.lo.x, proto.bounds().lo.x - 10, 1e-9);
  EXPECT_NEAR(region.hi.y, proto.bounds().hi.y + 10, 1e-9);
  double mean_delta = 0;
  for (int k = 0; k < 200; ++k) {
    const Environment e = set.train(k);
    // 10 operations, each +1 or -1 pole.
    const int delta = static_cast<int>(e.map.size()) - 100;
    EXPECT_LE(std::abs(delta), 10);
    EXPECT_EQ((delta + 10) % 2, 0);
    mean_delta += delta;
    for (const Pole& p : e.map.poles) {
      ASSERT_GE(p.x, region.lo.x - 1e-3);
      ASSERT_LE(p.x, region.hi.x + 1e-3);
    }
  }
  EXPECT_NEAR(mean_delta / 200, 0.0, 1.0);
  EXPECT_EQ(set.train(3).map.hash(), set.train(3).map.hash());
  EXPECT_NE(set.train(3).map.hash(), set.train(4).map.hash());
}

TEST(DomainShift, OperationsAreAppearancesOrRemovals) {
  PoleMap m;
  for (int i = 0; i < 50; ++i) m.poles.push_back({static_cast<float>(i), 0});
  Rng rng(4);
  const Box region{{100, 100}, {200, 200}};
  PoleMap shifted = m;
  apply_domain_shift(shifted, 20, region, 0.5, rng);
  // Survivors keep their order; new poles lie in the region.
  std::size_t j = 0;
  int appeared = 0;
  for (const Pole& p : shifted.poles) {
    if (p.x >= 100) {
      ++appeared;
      continue;
    }
    while (j < m.size() && !(m.poles[j] == p)) ++j;
    ASSERT_LT(j, m.size()) << "a survivor out of order";
  }
  // A removal may take a pole that appeared earlier, so only bounds and parity are fixed.
  const int delta = static_cast<int>(shifted.size()) - 50;
  EXPECT_LE(std::abs(delta), 20);
  EXPECT_EQ((delta + 20) % 2, 0);
  EXPECT_LE(appeared, 20);
  EXPECT_GT(appeared, 0);
  PoleMap only_appear = m;
  apply_domain_shift(only_appear, 7, region, 1.0, rng);
  EXPECT_EQ(only_appear.size(), 57u);
  PoleMap only_remove = m;
  apply_domain_shift(only_remove, 7, region, 0.0, rng);
  EXPECT_EQ(only_remove.size(), 43u);
}

TEST(DomainShift, TestEnvironmentDiffersFromItsSource) {
  Rng rng(2);
  const PoleMap proto = make_prototype(layout(LayoutType::Road), rng);
  DomainShiftDef def;
  const EnvironmentSet set(proto, def, 5, 10.0);
  for (int k = 0; k < 10; ++k) {
    const Environment test = set.test(k);
    ASSERT_GE(test.source, 0);
    ASSERT_LT(test.source, def.train_environments);
    const Environment source = set.train(test.source);
    const int m = static_cast<int>(std::lround(0.1 * source.map.size()));
    const int delta = static_cast<int>(test.map.size()) - static_cast<int>(source.map.size());
    EXPECT_LE(std::abs(delta), m);
    EXPECT_EQ((delta + m) % 2, 0);
    // Count poles of the source missing from the test environment: the removals.
    std::size_t j = 0, kept = 0;
    for (const Pole& p : source.map.poles) {
      std::size_t at = j;
      while (at < test.map.size() && !(test.map.poles[at] == p)) ++at;
      if (at < test.map.size()) {
        ++kept;
        j = at + 1;
      }
    }
    const int removed = static_cast<int>(source.map.size() - kept);
    const int appeared = static_cast<int>(test.map.size() - kept);
    // Removals may take poles that appeared earlier: at most m changes survive.
    EXPECT_LE(removed + appeared, m);
    EXPECT_GT(removed, 0);
    EXPECT_GT(appeared, 0);
    EXPECT_GT(m, 100);
  }
  EXPECT_EQ(set.test(2).map.hash(), set.test(2).map.hash());
}

TEST(DomainShift, ThousandRoadEnvironmentsAreCompact) {
  Rng rng(2);
  const EnvironmentSet set(make_prototype(layout(LayoutType::Road), rng), DomainShiftDef{}, 5, 10.0);
  std::size_t bytes = 0;
  for (int k = 0; k < 1000; ++k) bytes += set.train(k).map.bytes();
  EXPECT_LT(bytes, 20u * 1000 * 1000);  // ~16 MB; the issue allows well under 100 MB
}
