// Shared cases of the map-matching tests: random maps and poses, a local map seen from a
// known pose with noise and outliers, whether a pose was recovered, a temporary file.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "core/geometry.h"
#include "core/rng.h"
#include "matching/localizer.h"

namespace amm::test {

inline std::vector<Vec2> random_points(Rng& rng, int n, Box box) {
  std::vector<Vec2> out;
  for (int i = 0; i < n; ++i) out.push_back({rng.uniform(box.lo.x, box.hi.x), rng.uniform(box.lo.y, box.hi.y)});
  return out;
}

inline Pose2 random_pose(Rng& rng, Box box) {
  return {{rng.uniform(box.lo.x, box.hi.x), rng.uniform(box.lo.y, box.hi.y)}, rng.uniform(-M_PI, M_PI)};
}

struct LocalCase {
  Pose2 truth;  // local frame origin in the map frame
  std::vector<Vec2> local;
  int true_count = 0;
};

// The map poles within `radius` of truth.p, seen in the frame `truth` with Gaussian
// noise, plus outliers (a fraction `outlier_frac` of the result) at least 1 m from any
// map pole, then shuffled.
inline LocalCase make_local(const std::vector<Vec2>& map, const Pose2& truth, double radius, double outlier_frac,
                            double noise, Rng& rng) {
  LocalCase c;
  c.truth = truth;
  for (const Vec2& m : map) {
    if ((m - truth.p).norm() <= radius) {
      const Vec2 l = truth.inverse_apply(m);
      c.local.push_back({l.x + rng.normal(0, noise), l.y + rng.normal(0, noise)});
    }
  }
  c.true_count = static_cast<int>(c.local.size());
  const int outliers = static_cast<int>(std::lround(outlier_frac / (1.0 - outlier_frac) * c.true_count));
  while (static_cast<int>(c.local.size()) < c.true_count + outliers) {
    const double a = rng.uniform(0, 2 * M_PI), r = radius * std::sqrt(rng.uniform());
    const Vec2 w = truth.p + Vec2{r * std::cos(a), r * std::sin(a)};
    bool near = false;
    for (const Vec2& m : map) near = near || (m - w).norm() < 1.0;
    if (!near) c.local.push_back(truth.inverse_apply(w));
  }
  for (std::size_t i = c.local.size(); i > 1; --i) std::swap(c.local[i - 1], c.local[rng.below(i)]);
  return c;
}

inline double pos_error(const Pose2& a, const Pose2& b) { return (a.p - b.p).norm(); }
inline double ang_error_deg(const Pose2& a, const Pose2& b) {
  return std::fabs(rad2deg(wrap_angle(a.theta - b.theta)));
}

inline bool recovered(const std::vector<PoseHypothesis>& h, const Pose2& truth, double max_m = 0.1,
                      double max_deg = 1.0) {
  return !h.empty() && pos_error(h[0].pose, truth) < max_m && ang_error_deg(h[0].pose, truth) < max_deg;
}

inline std::string write_temp(const std::string& name, const std::string& text) {
  const std::filesystem::path p = std::filesystem::path(::testing::TempDir()) / name;
  std::ofstream(p) << text;
  return p.string();
}

}  // namespace amm::test
