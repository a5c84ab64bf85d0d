// The local map descriptor (LMD): a 64-bit code of the local map in the ICS.
//
// Promise: two grid x grid maps of `cell` metre cells centred on the ICS origin (cell
// (row, col) covers x in [-g/2 + col, -g/2 + col + 1) * cell, y likewise; index
// row * grid + col): positive = a landmark lies in the cell; negative = the cell has no
// landmark and some ray swept it (one of a 3 x 3 lattice of points in it is free space). Each binary
// vector X (grid^2 long) is hashed by Y = P X, P a D x grid^2 Gaussian matrix regenerated
// from `seed` (never stored; the same matrix for both maps), folded z[j] = sum over
// i = j mod Z of y[i], bit j = (z[j] > 0). Bits 0..Z-1 of the code are the positive
// map's, bits 32..32+Z-1 the negative map's. An empty local map gives code 0.
#pragma once

#include <cstdint>
#include <vector>

#include "perception/local_map.h"

namespace amm {

struct DescriptorDef {
  int grid = 8;                   // cells per side
  double cell = 1.0;              // m
  int projection_rows = 64;       // D
  int fold = 32;                  // Z, at most 32
  std::uint64_t seed = 20240607;  // the projection matrix's seed
  // Throws InputError unless grid in [1, 1024], cell positive, projection_rows in
  // [1, 65536] and fold in [1, 32] (the code has 32 bits per map).
  void validate() const;
};

// The binary occupancy vectors of the two maps (for inspection and tests).
struct DescriptorGrids {
  std::vector<std::uint8_t> positive, negative;  // grid * grid each
};

class DescriptorEncoder {
 public:
  explicit DescriptorEncoder(const DescriptorDef& def);  // def.validate() first
  const DescriptorDef& def() const { return def_; }

  DescriptorGrids grids(const LocalMap& map, const Pose2& ics) const;
  std::uint64_t encode(const LocalMap& map, const Pose2& ics) const;
  // The hash of one binary vector: Z bits.
  std::uint32_t hash(const std::vector<std::uint8_t>& x) const;
  // The same hash by the definition: Y = P X, then the fold, as written (for tests).
  std::uint32_t hash_direct(const std::vector<std::uint8_t>& x) const;
  // The D x grid^2 projection matrix, row-major (regenerated from the seed).
  const std::vector<double>& projection() const { return p_; }

 private:
  DescriptorDef def_;
  int n_;                       // grid^2
  std::vector<double> p_;       // D x n
  std::vector<double> folded_;  // n x Z: column c of the folded matrix, contiguous
};

}  // namespace amm
