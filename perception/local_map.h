// The agent's local map, in its odometry frame, growing over an episode.
//
// Promise: built only from what the robot senses (scans) and its odometry estimate;
// no ground-truth pole ids are read. Positive part: landmark points estimated from runs
// of adjacent rays that hit (a run of two or more: the circle of the known pole radius
// through its first and last end points; a single hit: the end point pushed back by the
// radius), merged with an existing landmark within merge_radius (hit-weighted running
// mean) or added. Negative part: free space swept by the rays
// before their end points, on a fine grid of free_resolution cells (dropped rays sweep
// nothing).
//
// Registration (LocalMapDef::registration, docs/LOCALIZATION.md "Registered local map"):
// with none (the paper's reading) every scan is merged at the odometry pose it is given,
// so the map accumulates the raw drift. With scan_to_map the scan's pole estimates are
// first associated with the map's landmarks near the pose predicted by the odometry
// increment (gated nearest neighbour, the gate from the odometry noise model) and the
// increment is corrected by a robust rigid fit (a consensus over one- and two-pole
// correspondences, then a least-squares refinement that keeps the odometry increment as a
// prior with the model's covariance); the scan is merged, and the free space swept, at the
// corrected pose. robot() is that pose. A noise-free odometry model is an exact prior:
// the map is then the one `none` builds, bit for bit.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "core/def_check.h"
#include "core/geometry.h"
#include "sim/odometry.h"
#include "sim/range_finder.h"

namespace amm {

enum class Registration { None, ScanToMap };
const char* registration_name(Registration r);  // "none", "scan_to_map"

struct LocalMapDef {
  double merge_radius = 0.25;     // m: a new estimate this close to a landmark updates it
  double cluster_gap = 0.3;       // m: adjacent hit end points closer than this are one pole
  double free_resolution = 0.25;  // m: cell size of the free-space grid
  double pole_radius = 0.1;       // m: the sensor model's pole radius (centre = surface + r)
  Registration registration = Registration::None;
  double registration_sigma = 0.05;  // m: std dev of a pole estimate against its landmark
  // The robot's odometry noise model: the prior of the registration. Not a key: filled
  // in from robot.odometry by make_episode_setup() (episode/episode.h).
  OdometryDef odometry;
  // Throws InputError unless every length is positive and finite and the enum is known.
  void validate() const;
};

// One pole estimate of a scan: its centre and the rays that support it.
struct PoleEstimate {
  Vec2 pos;
  int hits = 0;
};

// What the latest registration did (scan_to_map only).
struct RegistrationResult {
  bool registered = false;  // a fit was made (the map had landmarks, the odometry is noisy)
  int estimates = 0;        // pole estimates of the scan
  int inliers = 0;          // of them, matched to a landmark after the fit
};

struct Landmark {
  Vec2 pos;      // local-map frame
  int hits = 0;  // rays that supported it (the running-mean weight)
  int seen = 0;  // the latest scan that supported it (LocalMap::scans() counts from 1)
};

// A sparse bit grid of free cells, in tiles of 64 x 64 cells.
class FreeGrid {
 public:
  explicit FreeGrid(double resolution = 0.25) : res_(resolution), inv_(1.0 / resolution) {}
  void clear() {
    tiles_.clear();
    last_key_ = kNoTile;
    last_ = nullptr;
  }
  void mark(Vec2 p);
  // Marks the cells of the points origin + dir * s for s = 0, resolution, 2 resolution,
  // ... while s < length (dir a unit vector).
  void mark_ray(Vec2 origin, Vec2 dir, double length);
  // mark_ray(origin, dirs[k], lengths[k]) for k = 0..n-1 (a length <= 0 marks nothing):
  // the same cells, with the tiles around the origin looked up once per call.
  void mark_rays(Vec2 origin, const Vec2* dirs, const double* lengths, int n);
  bool is_free(Vec2 p) const;
  // Whether mark_rays uses its AVX2 path (on when the CPU has AVX2; the same cells
  // either way, tests/perception compares them). set_simd(false) forces the portable
  // path (tests and benchmarks); it returns the previous setting. Process-wide.
  static bool simd_enabled();
  static bool set_simd(bool on);
  double resolution() const { return res_; }
  std::size_t tiles() const { return tiles_.size(); }
  std::size_t count() const;  // free cells

 private:
  struct Tile {
    std::uint64_t rows[64] = {};
  };
  static constexpr std::int64_t kNoTile = INT64_MIN;

  static std::int64_t key(std::int64_t tx, std::int64_t ty) { return (tx << 32) ^ (ty & 0xffffffff); }
  // floor(v) for |v| < 2^39 (no clamp): the offset makes the truncation a floor.
  static std::int64_t offset_floor(double v) {
    constexpr double kOffset = 1099511627776.0;  // 2^40
    return static_cast<std::int64_t>(v + kOffset) - static_cast<std::int64_t>(kOffset);
  }
  // floor(v) for |v| < 2^39 without a libm call (the default build has no SSE4.1).
  // Values beyond (and NaN) saturate to the edge cell: never undefined behaviour, and
  // the scenario's ranges keep real maps far inside (docs/RELIABILITY.md).
  static std::int64_t cell_floor(double v) {
    constexpr double kLimit = 549755813888.0;  // 2^39
    // Strict comparisons (same values as >=, <=): they compile to maxsd/minsd, no branch.
    v = v > -kLimit ? v : -kLimit;  // NaN -> -kLimit
    v = v < kLimit ? v : kLimit;
    return offset_floor(v);
  }
  void set(std::int64_t cx, std::int64_t cy);
  double res_, inv_;
  std::unordered_map<std::int64_t, Tile> tiles_;
  std::int64_t last_key_ = kNoTile;  // one-entry cache: consecutive marks hit the same tile
  Tile* last_ = nullptr;

 public:
  // is_free() for many nearby points: remembers the last tile it found.
  class Reader {
   public:
    explicit Reader(const FreeGrid& g) : g_(g) {}
    bool is_free(Vec2 p);

   private:
    const FreeGrid& g_;
    std::int64_t key_ = kNoTile;
    const Tile* tile_ = nullptr;
  };
};

class LocalMap {
 public:
  explicit LocalMap(const LocalMapDef& def = {});
  void clear();
  // Adds a scan taken at `odometry` (the robot's pose estimate in the odometry frame):
  // registered first under scan_to_map, then merged at robot().
  void add_scan(const Scan& scan, const Pose2& odometry);
  // The robot's pose at the latest scan in the local-map frame: the odometry pose under
  // none (and before any scan), the corrected pose under scan_to_map.
  const Pose2& robot() const { return robot_; }
  const RegistrationResult& last_registration() const { return registration_; }
  // The pole estimates of a scan taken at `pose`, in the frame `pose` is given in, in the
  // order add_scan merges them.
  void estimate_poles(const Scan& scan, const Pose2& pose, std::vector<PoleEstimate>& out) const;

  const std::vector<Landmark>& landmarks() const { return landmarks_; }
  int scans() const { return scans_; }  // scans added since clear()
  // The latest scan's pole estimates in the robot frame (relative to robot()).
  const std::vector<Vec2>& last_estimates() const { return last_estimates_; }
  const FreeGrid& free_space() const { return free_; }
  const LocalMapDef& def() const { return def_; }
  // Index of the landmark nearest to p, or -1 when there is none.
  int nearest(Vec2 p) const;

 private:
  void add_estimate(Vec2 p, int hits);
  std::int64_t cell_key(Vec2 p) const;
  // The scan's pose in the local-map frame under scan_to_map (see the header comment).
  Pose2 register_scan(const Scan& scan, const Pose2& odometry);

  LocalMapDef def_;
  Pose2 robot_;
  Pose2 last_odometry_;
  bool have_scan_ = false;
  int scans_ = 0;
  std::vector<Vec2> last_estimates_;
  RegistrationResult registration_;
  std::vector<Landmark> landmarks_;
  // Landmark ids by merge cell (merge_radius cells), for merging without a full scan.
  std::unordered_map<std::int64_t, std::vector<int>> by_cell_;
  FreeGrid free_;
};

}  // namespace amm
