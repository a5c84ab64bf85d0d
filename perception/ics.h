// The invariant coordinate system (ICS): a frame fixed to the structure of the
// landmarks around the robot, so the same place gives the same descriptor and the same
// action frame from any viewpoint.
//
// Promise (all in the odometry frame):
// - axis: the angle theta in [0, 180) degrees, in axis_step_deg steps from the odometry
//   x-axis, that maximizes the Shannon entropy of the histogram (bin_size bins, edges at
//   multiples of bin_size from the smallest coordinate, so the origin does not matter) of
//   the landmarks' coordinates along theta; only
//   landmarks within `range` of the robot count. The entropy of 1 m bins is a step
//   function with plateaus and binning luck, so (1) it is averaged over bin_phases bin
//   offsets (0, 1/P, ... of a bin), and (2) every angle within entropy_tolerance of the
//   maximum is a candidate, of which the one along which the landmarks spread most
//   (largest variance: the principal direction) wins; exact ties by the smallest angle.
//   (3) refine_axis: when the exact principal direction lies within one step of the
//   winner it is the axis (so the axis turns with the robot, not in 1-degree snaps).
//   With (1) and (2) a line of poles gives its own angle (measured: 400 of 400 random
//   lines within 1 degree; the plain rule missed 89). Of theta and theta + 180 (the sign):
//   sign = heading: the one whose +x is closer to the robot's heading (exactly 90 degrees
//   apart: theta); sign = sparse_side: the one toward which fewer landmarks of the whole
//   local map lie (projection on the axis from the origin > 0), the heading rule on a tie
//   (docs/DESIGN.md, "ICS sign"). Fewer than two landmarks in range: the robot's heading.
//   axis_rule = robust (docs/DESIGN.md, "ICS axis under domain shift"): the same rule run on
//   the landmarks of the dominant straight edge only, within robust_window_deg of that
//   edge's direction, so landmarks off the edge (appearance poles) cannot tilt it. The
//   edge: of every pair of landmarks at least robust_min_pair m apart (all pairs, in
//   index order: deterministic, no random draws), the line through it with the most
//   landmarks within robust_inlier_distance (first pair on a tie); its landmarks'
//   principal direction is the coarse angle. Fewer than robust_min_inliers on the best
//   line (no edge): the entropy rule on all landmarks. axis_rule = entropy (default) is
//   the paper's rule above, unchanged.
// - origin: the robot's position, moved to the nearest landmark when that one is within
//   origin_snap (Td).
// - mode none: the robot's own frame; axis: ICS axis at the robot's position;
//   axis_origin: both.
#pragma once

#include <vector>

#include "core/geometry.h"
#include "perception/local_map.h"

namespace amm {

enum class IcsMode { None, Axis, AxisOrigin };
const char* ics_mode_name(IcsMode m);  // "none", "axis", "axis+origin"

// Which of the two directions of the axis is +x (see the promise above).
enum class IcsSign { Heading, SparseSide };
const char* ics_sign_name(IcsSign s);  // "heading", "sparse_side"

// How the axis angle is found: the paper's entropy rule, or the entropy rule on the
// dominant straight edge's landmarks (see the promise above).
enum class IcsAxisRule { Entropy, Robust };
const char* ics_axis_rule_name(IcsAxisRule r);  // "entropy", "robust"

// The robust rule's constants (not keys).
inline constexpr double robust_inlier_distance = 0.3;  // m from the line
inline constexpr double robust_min_pair = 2.0;         // m between the two points of a line
inline constexpr int robust_min_inliers = 5;           // landmarks on the line for an edge
inline constexpr double robust_window_deg = 5.0;       // entropy search around the edge

struct IcsDef {
  IcsMode mode = IcsMode::AxisOrigin;
  double axis_step_deg = 1.0;
  double bin_size = 1.0;                         // m
  double origin_snap = 1.0;                      // m (Td)
  double range = 10.0;                           // m: landmarks used for the axis (the ORF range)
  double entropy_tolerance = 0.1;                // nats: angles this close to the maximum are ties
  int bin_phases = 4;                            // bin offsets the entropy is averaged over (1..16)
  bool refine_axis = true;                       // sub-step refinement to the principal direction
  IcsSign sign = IcsSign::Heading;               // +x: nearer the heading, or toward fewer landmarks
  IcsAxisRule axis_rule = IcsAxisRule::Entropy;  // the paper's rule, or on the dominant edge
  // Throws InputError unless axis_step_deg in (0, 180], bin_size and range positive,
  // origin_snap and entropy_tolerance at least 0, bin_phases in [1, 16], sign a sign and
  // axis_rule a rule.
  void validate() const;
};

// Entropy-maximizing axis angle in [0, pi) for landmark points relative to `center`
// (before the 180-degree rule); -1 when fewer than two points are given.
double max_entropy_axis(const std::vector<Vec2>& points, Vec2 center, const IcsDef& def);

// axis_rule robust: the entropy rule on the dominant straight edge's landmarks within
// robust_window_deg of its direction; max_entropy_axis() on all points when no line holds
// robust_min_inliers. -1 when fewer than two points are given.
double robust_entropy_axis(const std::vector<Vec2>& points, Vec2 center, const IcsDef& def);
// The dominant line's landmarks (indices into points, ascending): the pair line with the
// most points within robust_inlier_distance; empty when it has fewer than
// robust_min_inliers.
std::vector<std::size_t> dominant_line(const std::vector<Vec2>& points);

// The pieces of the axis rule that every implementation of it shares: the fast
// max_entropy_axis() above and the plain loops it is tested and benchmarked against.
struct SecondMoments {
  double sxx = 0, sxy = 0, syy = 0;  // about the points' mean
};
// Writes the points relative to `center` to xs and ys (points.size() each) and returns
// their second moments.
SecondMoments centered_points(const std::vector<Vec2>& points, Vec2 center, double* xs, double* ys);
// Step (3): `chosen` replaced by the principal direction of `m` when refine_axis is on and
// that direction lies within one axis step of it.
double refined_axis(double chosen, const SecondMoments& m, const IcsDef& def);
// Steps (2) and (3) written as the plain rule: entropy[s] is the entropy of angle
// s * axis_step_deg; of the angles within entropy_tolerance of the largest, the first
// whose variance exceeds the best so far by a relative 1e-12, refined.
double axis_from_entropies(const std::vector<double>& entropy, const SecondMoments& m, const IcsDef& def);

// The ICS frame for a robot at `robot` (odometry frame) with this local map. `find_axis`
// is the axis search (a benchmark passes its baseline; everything else nullptr: the one
// def.axis_rule names).
using AxisFinder = double (*)(const std::vector<Vec2>& points, Vec2 center, const IcsDef& def);
Pose2 compute_ics(const LocalMap& map, const Pose2& robot, const IcsDef& def, AxisFinder find_axis = nullptr);

}  // namespace amm
