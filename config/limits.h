// The scenario loader's limits (documented in docs/SCENARIOS.md, "Size limits", and
// docs/RELIABILITY.md): sizes and work budgets a scenario may not exceed.
#pragma once

#include <cstddef>

#include "core/atomic_file.h"
#include "sim/layout.h"

namespace amm::scenario_detail {

inline constexpr std::size_t kMaxInputBytes = 1 << 20;  // a scenario file or one --set value
inline constexpr std::size_t kMaxDepth = 64;            // YAML nesting levels
inline constexpr std::size_t kMaxNodes = 100000;        // YAML nodes, aliases expanded
inline constexpr std::size_t kMaxNameLength = 64;
inline constexpr std::size_t kMaxLayouts = 64;
inline constexpr std::size_t kMaxMethods = 64;
inline constexpr int kMaxSeeds = 1000;         // replicates of one run
inline constexpr double kMaxCoordinate = 1e5;  // m; Box2D works in 32-bit floats
inline constexpr double kMaxLength = 1e5;      // m; radius, spacing
inline constexpr double kMaxPoleRadius = 100;  // m; pole and robot radius
inline constexpr double kMaxRange = 1e4;       // m; ORF max_range
inline constexpr double kMaxCircularCount = 1e6;
inline constexpr double kMaxPrototypePoles = amm::kMaxPrototypePoles;  // sim/layout.h
inline constexpr double kMaxTotalPoles = 2e9;                          // over all environments of one layout
inline constexpr std::size_t kMaxTranslationSteps = 100;
inline constexpr std::size_t kMaxRotations = 360;
inline constexpr double kMaxActions = 100000;
inline constexpr double kMinBytesPerCsvPole = 4;  // "x,y\n": upper bound on a CSV's poles
inline constexpr double kMaxTrainingSteps = 1e8;  // learned methods: each step may add a memory item
// Work budgets (docs/SCENARIOS.md, "Size limits"; docs/RELIABILITY.md).
inline constexpr double kMaxFreeSamplesPerScan = 1e7;                          // rays * max_range / free_resolution
inline constexpr double kMaxRunSteps = 1e8;                                    // episode steps of a whole run
inline constexpr double kMaxRunFreeSamples = 1e12;                             // free-space samples of a whole run
inline constexpr double kMaxCsvBytes = static_cast<double>(kMaxPoleCsvBytes);  // a file layout

}  // namespace amm::scenario_detail
