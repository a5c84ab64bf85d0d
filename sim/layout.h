// Layout prototypes: circular park, pole-lined road, rectangular parking lot,
// or a map read from a CSV file.
//
// Promise: a prototype is a pure function of (LayoutDef, seed): the same def and seed
// give the same poles, bit for bit.
#pragma once

#include <string>

#include "core/error.h"
#include "core/rng.h"
#include "sim/pole_map.h"

namespace amm {

enum class LayoutType { Circular, Road, Rectangular, File };
const char* layout_type_name(LayoutType t);

struct LayoutDef {
  // Label used in outputs (curves.csv, summary.json); defaults to the type name.
  std::string name = "circular";
  LayoutType type = LayoutType::Circular;

  // circular: pole i at angle (i + r_i) * 2*pi / count on a circle, r_i ~ U[0,1).
  Vec2 center{500, 500};
  double radius = 40;  // m
  int count = 100;

  // road: first pole at road_start, then x_i = x_{i-1} + r * spacing until x > road_end_x.
  Vec2 road_start{0, 500};
  double road_end_x = 1000;

  // rectangular: the same incremental rule along the perimeter of [rect_min, rect_max],
  // counter-clockwise from rect_min.
  Vec2 rect_min{400, 400};
  Vec2 rect_max{600, 600};

  // road and rectangular: the increment is r * spacing, r ~ U[0,1) (ΔL, m).
  double spacing = 1.0;

  // file: CSV with `x,y` per line, header optional; relative paths are resolved by the
  // scenario loader against the scenario file's folder.
  std::string file;

  double pole_radius = 0.1;  // m, every pole

  // About how many poles a generated layout has: count (circular), 2 / spacing per metre
  // of road or perimeter (the increment's mean is spacing / 2); 0 for a file layout.
  double expected_poles() const;
  // Throws InputError unless the fields the type uses can be generated as documented:
  // pole_radius in (0, 100] m; coordinates within kMaxPoleCoordinate; radius and spacing
  // in (0, 1e5] m; count in [1, 1e6]; end_x above start.x; max above min in x and y;
  // at most kMaxPrototypePoles expected poles; a non-empty file path. The scenario loader
  // checks the same ranges with the key's location (docs/SCENARIOS.md, "Layouts").
  void validate() const;
};

struct LayoutError : InputError {
  using InputError::InputError;
};

// Builds the prototype after def.validate(). Throws LayoutError (naming file and line)
// for a bad CSV.
PoleMap make_prototype(const LayoutDef& def, Rng& rng);

// Coordinates a pole file may hold: poles are stored as floats, which carry |v| <= 1e5 m
// to within 4 mm (half of 2^-7 m); the same limit as generated layouts
// (docs/SCENARIOS.md, docs/RELIABILITY.md).
inline constexpr double kMaxPoleCoordinate = 1e5;
inline constexpr std::size_t kMaxFilePoles = 10'000'000;
// A generated prototype's budget (LayoutDef::expected_poles()).
inline constexpr double kMaxPrototypePoles = 1e7;

// Reads a pole CSV (blank lines and lines starting with '#' skipped). With a header
// (a first line of non-numbers) the columns are found by name: `x` and `y` must be
// among them (`x,y`, `pole,x,y` as `amm poles` prints, any order, case-insensitive);
// without one, x and y are the first two fields. Throws LayoutError
// "FILE:LINE:COL: ..." on bad input, coordinates beyond kMaxPoleCoordinate or more than
// kMaxFilePoles poles; read_pole_csv() also for an unreadable, non-regular or too large
// file (core/atomic_file.h).
PoleMap read_pole_csv(const std::string& path);
PoleMap parse_pole_csv(const std::string& text, const std::string& name);

}  // namespace amm
