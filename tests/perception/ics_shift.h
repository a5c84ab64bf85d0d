// The ICS axis under a local domain shift: local maps of a straight edge or a rectangle
// corner seen from random poses within the ORF range, with appearance poles added and
// poles removed, and the axis error of an ICS rule on them (docs/EXPERIMENTS.md, "ICS
// axis under domain shift"; `ics_shift_table` prints the table).
//
// Promise: one local map is a pure function of (scene, fraction, seed, index): its draws
// come from Rng::stream(seed, "ics-shift/<scene>", index), so both rules see the same
// maps. The scene, in a frame rotated by phi ~ U[0, 180) degrees about the robot:
// - edge: poles along a line (a road, or a rectangle side away from its corners) by the
//   layouts' spacing rule (each r * spacing after the last, r ~ U[0, 1), spacing 1 m)
//   over 30 m; the robot at U(-3, 3) m along it and 0.5 to 8 m beside it (either side).
// - corner: two sides of a rectangle meeting at a right angle, 15 m each, by the same
//   rule; the robot uniform in [-2, 8] m x [-2, 8] m from the corner (not within 0.5 m
//   of a side).
// The scene, the robot's pose and phi come from that stream; the shift from its own,
// Rng::stream(seed, "ics-shift/<scene>/shift", index), so every fraction shifts the same
// scene seen from the same pose.
// Shift: n = the poles within the range (10 m) of the robot; round(fraction * n)
// operations, each an appearance with probability 0.5 (a pole uniform in the disc of the
// range around the robot, at least 0.6 m from it) or else the removal of a uniform pole
// within the range. Then one noise-free scan of the default range finder from the
// robot's pose (heading uniform) into a fresh local map, and compute_ics with `def`.
// Error: the angle between the ICS axis and the edge direction, modulo 180 degrees for
// an edge and modulo 90 for a corner (either side is the structure's axis), in degrees.
// Change: the angle (modulo 180) between the ICS axis of the shifted map and that of the
// same scene unshifted, the same pose: what the shift alone does to the axis.
#pragma once

#include <cstdint>
#include <vector>

#include "perception/ics.h"
#include "perception/local_map.h"

namespace amm::test {

enum class EdgeScene { Edge, Corner };
const char* edge_scene_name(EdgeScene s);  // "edge", "corner"

// One local map as the promise says (range: the ORF's and the ICS's, 10 m by default).
struct ShiftedScene {
  LocalMap map;
  Pose2 pose;           // the robot (odometry frame = the rotated scene's frame)
  double phi = 0;       // the edge direction, radians
  double period = 180;  // degrees: 180 for an edge, 90 for a corner
};
ShiftedScene shifted_scene(EdgeScene scene, double fraction, double range, std::uint64_t seed, std::uint64_t index);
// The ICS axis (compute_ics in mode axis) of the scene against its edge, degrees.
double axis_error_deg(const ShiftedScene& s, const IcsDef& def);
double shifted_axis_error_deg(EdgeScene scene, double fraction, const IcsDef& def, std::uint64_t seed,
                              std::uint64_t index);
double shift_axis_change_deg(EdgeScene scene, double fraction, const IcsDef& def, std::uint64_t seed,
                             std::uint64_t index);

struct AxisErrorStats {
  double median = 0, p95 = 0, max = 0;  // degrees (p95: linear interpolation)
  double within_1deg = 0;               // fraction of maps with an error of at most 1 degree
  double above_45deg = 0;               // fraction above 45 degrees (a corner's sides swapped)
  int maps = 0;
};
// Maps index 0 .. maps-1: their errors against the edge, or (change) the axis changes.
AxisErrorStats shifted_axis_errors(EdgeScene scene, double fraction, const IcsDef& def, std::uint64_t seed, int maps,
                                   bool change = false);

}  // namespace amm::test
