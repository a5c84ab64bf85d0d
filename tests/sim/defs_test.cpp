// The simulator's Defs refuse bad values where they are consumed (World, RangeFinder,
// Odometry) with a clear InputError, also when built in code.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/error.h"
#include "sim/environment.h"
#include "sim/layout.h"
#include "sim/odometry.h"
#include "sim/range_finder.h"
#include "sim/robot.h"
#include "sim/world.h"
#include "support/errors.h"

namespace amm {
namespace {

using test::error_of_type;

TEST(SimDefs, RangeFinderRefusesBadRays) {
  auto orf = [](auto edit) { return test::refused<RangeFinder, RangeFinderDef>(edit); };
  EXPECT_EQ(orf([](RangeFinderDef& d) { d.rays = 0; }), "orf.rays must be in [1, 36000], got 0");
  EXPECT_EQ(orf([](RangeFinderDef& d) { d.resolution_deg = 0; }), "orf.resolution_deg must be in (0, 360], got 0");
  EXPECT_EQ(orf([](RangeFinderDef& d) { d.dropout = 1.5; }), "orf.dropout must be in [0, 1], got 1.5");
  EXPECT_EQ(error_of_type([] { RangeFinder f(RangeFinderDef{}); }), "(no error)");
}

TEST(SimDefs, WorldAndOdometryRefuseBadValues) {
  LayoutDef l;
  Rng rng(1);
  const PoleMap map = make_prototype(l, rng);
  EXPECT_EQ(error_of_type([&] {
              World w(map, WorldDef{-0.1, 0.3});
            }),
            "world.pole_radius must be positive and finite, got -0.1");
  OdometryDef o;
  o.rotation_noise_deg = -1;
  EXPECT_EQ(error_of_type([&] { Odometry x(o); }), "odometry.rotation_noise_deg must be at least 0 and finite, got -1");
  RobotDef r;
  r.radius = 0;
  EXPECT_EQ(error_of_type([&] { r.validate(); }), "robot.radius must be positive and finite, got 0");
}

TEST(SimDefs, EnvironmentSetRefusesABadDomainShift) {
  LayoutDef l;
  Rng rng(1);
  DomainShiftDef d;
  d.test_environments = 0;
  EXPECT_EQ(error_of_type([&] { EnvironmentSet e(make_prototype(l, rng), d, 1, 10); }),
            "domain_shift.test_environments must be at least 1 and finite, got 0");
  d = DomainShiftDef{};
  d.appearance_probability = 2;
  EXPECT_EQ(error_of_type([&] { EnvironmentSet e(make_prototype(l, rng), d, 1, 10); }),
            "domain_shift.appearance_probability must be in [0, 1], got 2");
}

TEST(SimDefs, LayoutRefusesWhatItCannotGenerate) {
  auto layout = [](LayoutType t, auto edit) {
    LayoutDef d;
    d.type = t;
    edit(d);
    Rng rng(1);
    return error_of_type([&] { make_prototype(d, rng); });
  };
  const auto none = [](LayoutDef&) {};
  for (LayoutType t : {LayoutType::Circular, LayoutType::Road, LayoutType::Rectangular})
    EXPECT_EQ(layout(t, none), "(no error)") << layout_type_name(t);
  EXPECT_EQ(layout(LayoutType::Circular, [](LayoutDef& d) { d.count = 0; }),
            "layout.count must be in [1, 1000000], got 0");
  EXPECT_EQ(layout(LayoutType::Circular, [](LayoutDef& d) { d.radius = -1; }),
            "layout.radius must be in (0, 100000], got -1");
  EXPECT_EQ(layout(LayoutType::Circular, [](LayoutDef& d) { d.pole_radius = 0; }),
            "layout.pole_radius must be in (0, 100], got 0");
  EXPECT_EQ(layout(LayoutType::Road, [](LayoutDef& d) { d.road_end_x = -5; }),
            "layout.end_x must be greater than start.x");
  EXPECT_EQ(layout(LayoutType::Road, [](LayoutDef& d) { d.spacing = std::nan(""); }),
            "layout.spacing must be in (0, 100000], got nan");
  EXPECT_EQ(layout(LayoutType::Road, [](LayoutDef& d) { d.road_start.y = 2e5; }),
            "layout.start.y must be in [-100000, 100000], got 200000");
  // In range one by one, too many poles together: refused before any is made.
  EXPECT_NE(layout(LayoutType::Road, [](LayoutDef& d) { d.spacing = 1e-5; }).find("more than 10^7 poles"),
            std::string::npos);
  EXPECT_EQ(layout(LayoutType::Rectangular,
                   [](LayoutDef& d) {
                     d.rect_max = {500, 300};
                   }),
            "layout.max must be greater than min in both x and y");
  EXPECT_EQ(layout(LayoutType::File, [](LayoutDef& d) { d.file.clear(); }),
            "layout.path must not be empty for a file layout");
  LayoutDef road;
  road.type = LayoutType::Road;
  road.road_start = {0, 0};
  road.road_end_x = 100;
  road.spacing = 0.5;
  EXPECT_DOUBLE_EQ(road.expected_poles(), 401);
}

}  // namespace
}  // namespace amm
