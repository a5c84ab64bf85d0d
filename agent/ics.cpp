#include "agent/ics.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace amm {

const char* ics_mode_name(IcsMode m) {
  switch (m) {
    case IcsMode::None: return "none";
    case IcsMode::Axis: return "axis";
    case IcsMode::AxisOrigin: return "axis+origin";
  }
  return "?";
}

double max_entropy_axis(const std::vector<Vec2>& points, Vec2 center, const IcsDef& def) {
  const std::size_t n = points.size();
  if (n < 2) return -1;
  const int steps = std::max(1, static_cast<int>(std::lround(180.0 / def.axis_step_deg)));
  const int phases = std::max(1, def.bin_phases);
  // Direction table, rebuilt only when the step changes.
  thread_local int table_steps = 0;
  thread_local std::vector<double> cos_t, sin_t;
  if (table_steps != steps) {
    cos_t.resize(static_cast<std::size_t>(steps));
    sin_t.resize(static_cast<std::size_t>(steps));
    for (int s = 0; s < steps; ++s) {
      cos_t[static_cast<std::size_t>(s)] = std::cos(deg2rad(s * def.axis_step_deg));
      sin_t[static_cast<std::size_t>(s)] = std::sin(deg2rad(s * def.axis_step_deg));
    }
    table_steps = steps;
  }
  thread_local std::vector<double> xs, ys, proj, clogc;
  thread_local std::vector<int> counts;
  xs.resize(n);
  ys.resize(n);
  proj.resize(n);
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) {
    xs[i] = points[i].x - center.x;
    ys[i] = points[i].y - center.y;
    mx += xs[i];
    my += ys[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxx = 0, sxy = 0, syy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += (xs[i] - mx) * (xs[i] - mx);
    sxy += (xs[i] - mx) * (ys[i] - my);
    syy += (ys[i] - my) * (ys[i] - my);
  }
  // H = log n - (1/n) sum c log c over bins: a table of c log c.
  clogc.resize(n + 1);
  for (std::size_t c = 0; c <= n; ++c) clogc[c] = c ? static_cast<double>(c) * std::log(static_cast<double>(c)) : 0.0;
  const double scale = phases / def.bin_size;  // coordinates in sub-bins
  const double log_n = std::log(static_cast<double>(n));

  std::vector<double> entropy(static_cast<std::size_t>(steps));
  for (int s = 0; s < steps; ++s) {
    const double c = cos_t[static_cast<std::size_t>(s)], si = sin_t[static_cast<std::size_t>(s)];
    double lo = 1e300, hi = -1e300;
    for (std::size_t i = 0; i < n; ++i) {
      proj[i] = (xs[i] * c + ys[i] * si) * scale;
      lo = std::min(lo, proj[i]);
      hi = std::max(hi, proj[i]);
    }
    // Sub-bin counts, edges from the smallest coordinate (the origin does not matter).
    const std::size_t P = static_cast<std::size_t>(phases);
    const std::size_t used = static_cast<std::size_t>(hi - lo) + 1 + 2 * P;
    if (counts.size() < used) counts.resize(used);
    std::fill(counts.begin(), counts.begin() + static_cast<std::ptrdiff_t>(used), 0);
    for (std::size_t i = 0; i < n; ++i) ++counts[static_cast<std::size_t>(static_cast<int>(proj[i] - lo)) + P];
    // The bins of phase p are the windows of P sub-bins starting at p mod P: one sliding
    // window gives every phase's sum of c log c.
    double acc[16] = {};
    int w = 0;
    for (std::size_t q = 0; q < P; ++q) {
      w += counts[q];
      acc[q] += clogc[static_cast<std::size_t>(w)];
    }
    for (std::size_t q = P, phase = 0; q < used; ++q) {
      w += counts[q] - counts[q - P];
      acc[phase] += clogc[static_cast<std::size_t>(w)];
      if (++phase == P) phase = 0;
    }
    double sum = 0;
    for (int p = 0; p < phases; ++p) sum += acc[p];
    entropy[static_cast<std::size_t>(s)] = log_n - sum / (static_cast<double>(n) * phases);
  }
  const double h_max = *std::max_element(entropy.begin(), entropy.end());
  double best_var = -1;
  int best = 0;
  for (int s = 0; s < steps; ++s) {
    if (entropy[static_cast<std::size_t>(s)] < h_max - def.entropy_tolerance) continue;
    const double c = cos_t[static_cast<std::size_t>(s)], si = sin_t[static_cast<std::size_t>(s)];
    const double var = sxx * c * c + 2 * sxy * c * si + syy * si * si;
    if (var > best_var * (1 + 1e-12) + 1e-15) {
      best_var = var;
      best = s;
    }
  }
  // Sub-step refinement: the landmarks' principal direction, when it lies within a step
  // of the winner, replaces it, so the axis turns exactly with the robot instead of
  // snapping to the odometry frame's 1-degree lattice.
  const double chosen = deg2rad(best * def.axis_step_deg);
  if (def.refine_axis && sxx + syy > 0) {
    double pca = 0.5 * std::atan2(2 * sxy, sxx - syy);
    if (pca < 0) pca += M_PI;
    double d = std::fabs(pca - chosen);
    d = std::min(d, M_PI - d);
    if (d <= deg2rad(def.axis_step_deg)) return pca;
  }
  return chosen;
}

Pose2 compute_ics(const LocalMap& map, const Pose2& robot, const IcsDef& def) {
  if (def.mode == IcsMode::None) return robot;
  Pose2 frame = robot;
  if (def.mode == IcsMode::AxisOrigin) {
    const int n = map.nearest(robot.p);
    if (n >= 0 && (map.landmarks()[static_cast<std::size_t>(n)].pos - robot.p).norm() <= def.origin_snap) {
      frame.p = map.landmarks()[static_cast<std::size_t>(n)].pos;
    }
  }
  std::vector<Vec2> near;
  const double r2 = def.range * def.range;
  for (const Landmark& l : map.landmarks()) {
    if ((l.pos - robot.p).norm2() <= r2) near.push_back(l.pos);
  }
  // Histogram bins are measured from the origin, so a snapped origin fixes them too.
  const double axis = max_entropy_axis(near, frame.p, def);
  if (axis >= 0) {
    // Of axis and axis + 180, the one closer to the heading.
    const double diff = wrap_angle(axis - robot.theta);
    frame.theta = std::fabs(diff) <= M_PI / 2 ? wrap_angle(axis) : wrap_angle(axis + M_PI);
  }
  return frame;
}

}  // namespace amm
