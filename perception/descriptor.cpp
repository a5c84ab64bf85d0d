#include "perception/descriptor.h"

#include <cmath>

#include "core/def_check.h"
#include "core/rng.h"

namespace amm {

void DescriptorDef::validate() const {
  check_closed(grid, 1, 1024, "descriptor.grid");
  check_positive(cell, "descriptor.cell");
  check_closed(projection_rows, 1, 65536, "descriptor.projection_rows");
  check_closed(fold, 1, 32, "descriptor.fold");
}

DescriptorEncoder::DescriptorEncoder(const DescriptorDef& def) : def_(validated(def)), n_(def.grid * def.grid) {
  Rng rng = Rng::stream(def_.seed, "lmd-projection", 0);
  p_.resize(static_cast<std::size_t>(def_.projection_rows) * static_cast<std::size_t>(n_));
  for (double& v : p_) v = rng.normal();
  // The fold is linear, so it folds into the matrix once: F[c][j] = sum_{i = j mod Z} P[i][c].
  folded_.assign(static_cast<std::size_t>(n_) * static_cast<std::size_t>(def_.fold), 0.0);
  for (int i = 0; i < def_.projection_rows; ++i) {
    for (int c = 0; c < n_; ++c) {
      folded_[static_cast<std::size_t>(c * def_.fold + i % def_.fold)] += p_[static_cast<std::size_t>(i * n_ + c)];
    }
  }
}

std::uint32_t DescriptorEncoder::hash(const std::vector<std::uint8_t>& x) const {
  double z[32] = {};
  for (int c = 0; c < n_; ++c) {
    if (!x[static_cast<std::size_t>(c)]) continue;
    const double* col = &folded_[static_cast<std::size_t>(c * def_.fold)];
    for (int j = 0; j < def_.fold; ++j) z[j] += col[j];
  }
  std::uint32_t bits = 0;
  for (int j = 0; j < def_.fold; ++j) bits |= static_cast<std::uint32_t>(z[j] > 0) << j;
  return bits;
}

std::uint32_t DescriptorEncoder::hash_direct(const std::vector<std::uint8_t>& x) const {
  std::vector<double> y(static_cast<std::size_t>(def_.projection_rows), 0.0);
  for (int i = 0; i < def_.projection_rows; ++i) {
    for (int c = 0; c < n_; ++c)
      y[static_cast<std::size_t>(i)] += p_[static_cast<std::size_t>(i * n_ + c)] * x[static_cast<std::size_t>(c)];
  }
  std::vector<double> z(static_cast<std::size_t>(def_.fold), 0.0);
  for (int i = 0; i < def_.projection_rows; ++i)
    z[static_cast<std::size_t>(i % def_.fold)] += y[static_cast<std::size_t>(i)];
  std::uint32_t bits = 0;
  for (int j = 0; j < def_.fold; ++j) bits |= static_cast<std::uint32_t>(z[static_cast<std::size_t>(j)] > 0) << j;
  return bits;
}

DescriptorGrids DescriptorEncoder::grids(const LocalMap& map, const Pose2& ics) const {
  const int g = def_.grid;
  const double half = 0.5 * g;
  DescriptorGrids out{std::vector<std::uint8_t>(static_cast<std::size_t>(n_), 0),
                      std::vector<std::uint8_t>(static_cast<std::size_t>(n_), 0)};
  const double reach2 = 2.0 * (half * def_.cell) * (half * def_.cell);  // the grid's corner
  // Pose2::apply / inverse_apply with their rotations computed once (the same values,
  // so the same points): a step asks for up to 9 g^2 points.
  const double ci = std::cos(-ics.theta), si = std::sin(-ics.theta);
  const double ca = std::cos(ics.theta), sa = std::sin(ics.theta);
  for (const Landmark& l : map.landmarks()) {
    if ((l.pos - ics.p).norm2() > reach2) continue;
    const Vec2 d = l.pos - ics.p;
    const Vec2 q{ci * d.x - si * d.y, si * d.x + ci * d.y};
    const double col = std::floor(q.x / def_.cell + half), row = std::floor(q.y / def_.cell + half);
    if (col < 0 || row < 0 || col >= g || row >= g) continue;
    out.positive[static_cast<std::size_t>(row * g + col)] = 1;
  }
  FreeGrid::Reader free_space(map.free_space());
  for (int row = 0; row < g; ++row) {
    for (int col = 0; col < g; ++col) {
      const auto i = static_cast<std::size_t>(row * g + col);
      if (out.positive[i]) continue;
      // Free when any of a 3 x 3 lattice of points in the cell is free space: a cell is
      // unknown only when no ray swept it, which does not flip with a small change of
      // viewpoint the way one sample at a shadow's edge does.
      bool free = false;
      for (int a = 0; a < 3 && !free; ++a) {
        for (int b = 0; b < 3 && !free; ++b) {
          const Vec2 q{(col - half + (1 + 2 * a) / 6.0) * def_.cell, (row - half + (1 + 2 * b) / 6.0) * def_.cell};
          free = free_space.is_free(ics.p + Vec2{ca * q.x - sa * q.y, sa * q.x + ca * q.y});
        }
      }
      out.negative[i] = free;
    }
  }
  return out;
}

std::uint64_t DescriptorEncoder::encode(const LocalMap& map, const Pose2& ics) const {
  const DescriptorGrids gr = grids(map, ics);
  return static_cast<std::uint64_t>(hash(gr.positive)) | (static_cast<std::uint64_t>(hash(gr.negative)) << 32);
}

}  // namespace amm
