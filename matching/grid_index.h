// A spatial index over a fixed set of points, for exact radius queries.
//
// Promise: queries are exact (every candidate's distance is checked). Each point is
// filed under every grid cell that comes within `reach` of it, so a query of radius
// <= reach (any_within, nearest) reads the one cell that contains the query point:
// one short contiguous run of points. for_each_within() answers any radius on an index
// built with reach 0 (each point filed once) and reports each point once. Cells are
// stored densely when the points' bounding box has few of them (a road, a park: up to
// 2^16 cells, 2^18 with reach > 0, or 4 a filing) and
// hashed into a table of about twice the filed entries otherwise (a city: memory stays
// O(points) whatever the extent). test_images() answers a run of any_within() queries
// up to an early exit, with AVX2 four at a time when the CPU has it (the same answers;
// tests/matching compares both paths with any_within).
#pragma once

#include <cstdint>
#include <vector>

#include "core/geometry.h"

namespace amm {

class GridIndex {
 public:
  GridIndex() = default;
  // cell > 0 and 0 <= reach <= cell (m).
  GridIndex(const std::vector<Vec2>& points, double cell, double reach = 0);

  double cell() const { return cell_; }
  double reach() const { return reach_; }
  bool dense() const { return dense_; }

  // Some point lies within `radius` of p (radius <= reach).
  bool any_within(Vec2 p, double radius) const {
    const double r2 = radius * radius;
    const std::uint64_t b = bucket(cell_x(p.x), cell_y(p.y));
    bool any = false;  // no early return: runs are short, and branches on hits mispredict
    for (std::uint32_t k = start_[b], e = start_[b + 1]; k < e; ++k) any |= (pts_[k] - p).norm2() <= r2;
    return any;
  }

  // Tests the images p_k = {c * qx[k] - s * qy[k] + t.x, s * qx[k] + c * qy[k] + t.y}
  // (each coordinate computed in that order with doubles, no fused multiply-add) in
  // order k = 0, 1, ... with any_within(p_k, radius) (radius <= reach) until more than
  // max_misses (>= 0) have missed or all m are tested. Returns how many were tested (the last
  // one the miss that exceeded max_misses, if any) and adds their hits to *hits; with
  // pos_tests (and pos_hits) not null, also ++pos_tests[k] and pos_hits[k] += hit for
  // each tested k. qx and qy hold m finite values and are readable (any values) up to
  // the next multiple of 4. The AVX2 path looks up four images at a time and stops at
  // the end of the block that holds the last test: the same answers, counts and records.
  std::size_t test_images(const double* qx, const double* qy, std::size_t m, double c, double s, Vec2 t, double radius,
                          int max_misses, int* hits, std::uint32_t* pos_tests, std::uint32_t* pos_hits) const;
  // Whether test_images uses its AVX2 path (on when the CPU has AVX2; the same
  // answers either way). set_simd(false) forces the portable path (tests and
  // benchmarks); it returns the previous setting. Process-wide.
  static bool simd_enabled();
  static bool set_simd(bool on);
  // Whether this index keeps sub-cell masks (a small dense grid with reach > 0), the
  // case where test_images' AVX2 path is faster than one any_within() at a time
  // (docs/PERFORMANCE.md, "Localization search, round 5").
  bool sub_cell_masks() const { return !near_.empty(); }

  // Id (index in the constructor's vector) of the nearest point within `radius` of p
  // (radius <= reach), or -1; ties go to the lower id. *d2 gets the squared distance.
  int nearest(Vec2 p, double radius, double* d2 = nullptr) const;

  // Calls f(id, point) for every point within `radius` of p (any radius; the index
  // must have reach 0).
  template <class F>
  void for_each_within(Vec2 p, double radius, F&& f) const {
    const double r2 = radius * radius;
    const std::int64_t x0 = cell_x(p.x - radius), x1 = cell_x(p.x + radius);
    const std::int64_t y0 = cell_y(p.y - radius), y1 = cell_y(p.y + radius);
    for (std::int64_t cy = y0; cy <= y1; ++cy) {
      for (std::int64_t cx = x0; cx <= x1; ++cx) {
        const std::uint64_t b = bucket(cx, cy);
        for (std::uint32_t k = start_[b], e = start_[b + 1]; k < e; ++k) {
          const Vec2 q = pts_[k];
          // Other cells may share a hashed bucket: take only this cell's points, once.
          if (cell_x(q.x) != cx || cell_y(q.y) != cy) continue;
          if ((q - p).norm2() <= r2) f(static_cast<int>(ids_[k]), q);
        }
      }
    }
  }

 private:
  // Cell coordinates count from an origin two cells below the bounding box and are
  // clamped to the grid: a point clamped onto a border cell is more than a cell away
  // from every filed point, so it still finds nothing within reach.
  std::int64_t cell_x(double x) const {
    double f = (x - origin_.x) * inv_;
    f = f < 0 ? 0 : (f > max_x_ ? max_x_ : f);
    return static_cast<std::int64_t>(f);
  }
  std::int64_t cell_y(double y) const {
    double f = (y - origin_.y) * inv_;
    f = f < 0 ? 0 : (f > max_y_ ? max_y_ : f);
    return static_cast<std::int64_t>(f);
  }
  std::uint64_t bucket(std::int64_t cx, std::int64_t cy) const {
    if (dense_) return static_cast<std::uint64_t>(cy * width_ + cx);
    // Multiply-shift hashing (the high bits of a product mix all the key's bits).
    const std::uint64_t h =
        static_cast<std::uint64_t>(cx) * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(cy) * 0xC2B2AE3D27D4EB4FULL;
    return h >> shift_;
  }

  double cell_ = 1, inv_ = 1, reach_ = 0;
  Vec2 origin_;
  double max_x_ = 0, max_y_ = 0;  // the largest cell coordinates
  bool dense_ = true;
  std::int64_t width_ = 1;                  // dense: cells per row
  int shift_ = 63;                          // hashed: 2^(64 - shift_) buckets
  std::vector<std::uint32_t> start_{0, 0};  // bucket b holds [start_[b], start_[b+1])
  // Grouped by bucket, then kPad unused entries (zeros): test_images' AVX2 path reads the
  // first kPad slots of a bucket's run whatever its length and masks the extra ones.
  static constexpr std::size_t kPad = 4;
  std::vector<Vec2> pts_ = std::vector<Vec2>(kPad);
  std::vector<std::uint32_t> ids_;  // original index of pts_[k]
  bool small_dense_ = true;         // dense, and every bucket index fits in an int32
  // Small dense grids with reach > 0: per cell, bit 4 sy + sx set when a point filed in
  // it lies within reach (and a margin far above any rounding) of its sub-cell (sx, sy)
  // of a 4 x 4 split. A lookup in a sub-cell whose bit is clear finds nothing, so
  // test_images' AVX2 path reads a run only for the images in marked sub-cells.
  std::vector<std::uint32_t> near_;

  std::size_t test_images_avx2(const double* qx, const double* qy, std::size_t m, double c, double s, Vec2 t,
                               double radius, int max_misses, int* hits, std::uint32_t* pos_tests,
                               std::uint32_t* pos_hits) const;
};

}  // namespace amm
