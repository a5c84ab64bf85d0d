// Least-squares rigid alignment in the plane (2D Procrustes / Umeyama without scale).
//
// Promise: fit_rigid_2d() returns the rotation and translation minimising
// sum_i |R(theta) from[i] + t - to[i]|^2 in closed form (no iteration, never a
// reflection), or nothing when the rotation is undetermined (fewer than two points, or
// all `from` points coincident).
#pragma once

#include <optional>
#include <vector>

#include "core/geometry.h"

namespace amm {

// from.size() == to.size(); the result maps `from` onto `to`: to ~ result.apply(from).
std::optional<Pose2> fit_rigid_2d(const std::vector<Vec2>& from, const std::vector<Vec2>& to);

}  // namespace amm
