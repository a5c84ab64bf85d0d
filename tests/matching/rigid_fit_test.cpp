// matching/rigid_fit.h: the Procrustes fit.
#include "matching/rigid_fit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
#include "core/rng.h"
#include "core/text.h"
#include "sim/layout.h"
#include "tests/support/matching_cases.h"

using namespace amm;
using namespace amm::test;

TEST(RigidFit, RecoversExactTransformAndIsLeastSquares) {
  Rng rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    const Pose2 t = random_pose(rng, {{-1000, -1000}, {1000, 1000}});
    std::vector<Vec2> from = random_points(rng, 2 + static_cast<int>(rng.below(20)), {{-20, -20}, {20, 20}});
    std::vector<Vec2> to;
    for (const Vec2& f : from) to.push_back(t.apply(f));
    const auto fit = fit_rigid_2d(from, to);
    ASSERT_TRUE(fit);
    EXPECT_LT(pos_error(*fit, t), 1e-8);
    EXPECT_LT(ang_error_deg(*fit, t), 1e-8);
    // With noise: no small perturbation of the fit has a lower squared error.
    for (Vec2& p : to) p = p + Vec2{rng.normal(0, 0.2), rng.normal(0, 0.2)};
    const Pose2 f = *fit_rigid_2d(from, to);
    auto sse = [&](const Pose2& q) {
      double s = 0;
      for (std::size_t i = 0; i < from.size(); ++i) s += (q.apply(from[i]) - to[i]).norm2();
      return s;
    };
    const double best = sse(f);
    for (int k = 0; k < 20; ++k) {
      const Pose2 g{f.p + Vec2{rng.normal(0, 1e-3), rng.normal(0, 1e-3)}, f.theta + rng.normal(0, 1e-4)};
      EXPECT_GE(sse(g), best - 1e-9);
    }
  }
  EXPECT_FALSE(fit_rigid_2d({{1, 1}}, {{2, 2}}));
  EXPECT_FALSE(fit_rigid_2d({{1, 1}, {1, 1}}, {{2, 2}, {3, 3}}));  // coincident: rotation undetermined
}
