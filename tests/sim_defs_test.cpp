// The simulator's Defs refuse bad values where they are consumed (World, RangeFinder,
// Odometry) with a clear InputError, also when built in code.
#include <gtest/gtest.h>

#include <string>

#include "core/error.h"
#include "sim/environment.h"
#include "support/errors.h"
#include "sim/layout.h"
#include "sim/odometry.h"
#include "sim/range_finder.h"
#include "sim/robot.h"
#include "sim/world.h"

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
  EXPECT_EQ(error_of_type([&] { World w(map, WorldDef{-0.1, 0.3}); }),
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

}  // namespace
}  // namespace amm
