#include "matching/grid_index.h"

#include <immintrin.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <stdexcept>

#include "core/cpu.h"

namespace amm {

GridIndex::GridIndex(const std::vector<Vec2>& points, double cell, double reach)
    : cell_(cell), inv_(1.0 / cell), reach_(reach) {
  if (!(cell > 0) || !(reach >= 0) || !(reach <= cell)) throw std::invalid_argument("GridIndex: bad cell or reach");
  Box box{{0, 0}, {0, 0}};
  if (!points.empty()) box = {points[0], points[0]};
  for (const Vec2& p : points) {
    box.lo = {std::min(box.lo.x, p.x), std::min(box.lo.y, p.y)};
    box.hi = {std::max(box.hi.x, p.x), std::max(box.hi.y, p.y)};
  }
  origin_ = {box.lo.x - 2 * cell, box.lo.y - 2 * cell};
  // Two empty cells beyond the box on every side.
  const double nx = std::floor((box.hi.x - origin_.x) * inv_) + 3, ny = std::floor((box.hi.y - origin_.y) * inv_) + 3;
  const double filings = static_cast<double>(points.size()) * (reach > 0 ? 4 : 1);
  // Up to 2^16 cells (2^18 with reach > 0: lookups on a road or a 200 m rectangle then
  // take the masked AVX2 path; such an index answers only exact, order-free queries, so
  // the layout never changes an answer) or 4 cells a filing.
  dense_ = nx * ny <= std::max(reach > 0 ? 262144.0 : 65536.0, 4 * filings);
  std::uint64_t buckets = 0;
  if (dense_) {
    width_ = static_cast<std::int64_t>(nx);
    max_x_ = nx - 1;
    max_y_ = ny - 1;
    buckets = static_cast<std::uint64_t>(nx * ny);
    small_dense_ = buckets < 0x7fffffffu;
  } else {
    small_dense_ = false;
    max_x_ = max_y_ = 0x1.0p52;
    buckets = std::bit_ceil<std::uint64_t>(std::max<std::uint64_t>(16, 2 * static_cast<std::uint64_t>(filings)));
    shift_ = 64 - std::countr_zero(buckets);
  }
  // (bucket, id) of every filing: a point goes to each cell within `reach` of it (the
  // range is widened by far more than the rounding of cell bounds, so no cell it
  // touches is left out; an extra cell costs nothing, a query checks distances).
  std::vector<std::pair<std::uint64_t, std::uint32_t>> filed;
  filed.reserve(static_cast<std::size_t>(filings));
  const double magnitude =
      std::max({std::fabs(box.lo.x), std::fabs(box.lo.y), std::fabs(box.hi.x), std::fabs(box.hi.y), 1.0});
  const double grow = reach > 0 ? reach + 1e-9 * (1 + reach) + 1e-12 * magnitude : 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec2 p = points[i];
    const std::int64_t own_x = cell_x(p.x), own_y = cell_y(p.y);
    const std::int64_t x0 = cell_x(p.x - grow), x1 = cell_x(p.x + grow);
    const std::int64_t y0 = cell_y(p.y - grow), y1 = cell_y(p.y + grow);
    for (std::int64_t cy = y0; cy <= y1; ++cy) {
      for (std::int64_t cx = x0; cx <= x1; ++cx) {
        // Its own cell (as cell_x/cell_y compute it, whatever the rounding), and the
        // cells whose nearest point to p lies within reach.
        if (cx != own_x || cy != own_y) {
          const double lx = origin_.x + static_cast<double>(cx) * cell_;
          const double ly = origin_.y + static_cast<double>(cy) * cell_;
          const double qx = std::clamp(p.x, lx, lx + cell_), qy = std::clamp(p.y, ly, ly + cell_);
          if ((Vec2{qx, qy} - p).norm2() > grow * grow) continue;
        }
        filed.emplace_back(bucket(cx, cy), static_cast<std::uint32_t>(i));
      }
    }
  }
  // A bucket's points in ascending id order (collisions between hashed cells are
  // harmless: a query checks distances, and for_each_within checks the cell).
  std::sort(filed.begin(), filed.end());
  filed.erase(std::unique(filed.begin(), filed.end()), filed.end());
  start_.assign(buckets + 1, 0);
  for (const auto& f : filed) ++start_[f.first + 1];
  for (std::uint64_t b = 0; b < buckets; ++b) start_[b + 1] += start_[b];
  pts_.assign(filed.size() + kPad, Vec2{});
  ids_.resize(filed.size());
  for (std::size_t k = 0; k < filed.size(); ++k) {
    pts_[k] = points[filed[k].second];
    ids_[k] = filed[k].second;
  }
  if (small_dense_ && reach > 0) {
    // The rounding of an image's cell coordinate, of a sub-cell's bounds and of a squared
    // distance is below 1e-15 of the magnitudes involved; the margin is 1e-9 of them.
    const double margin = 1e-9 * (1 + magnitude + 4 * cell_);
    const double r2 = (reach + margin) * (reach + margin);
    near_.assign(buckets, 0);
    for (const auto& f : filed) {
      const Vec2 p = points[f.second];
      const std::int64_t cx = static_cast<std::int64_t>(f.first) % width_,
                         cy = static_cast<std::int64_t>(f.first) / width_;
      for (int sy = 0; sy < 4; ++sy) {
        for (int sx = 0; sx < 4; ++sx) {
          const double lx = origin_.x + (static_cast<double>(cx) + 0.25 * sx) * cell_;
          const double ly = origin_.y + (static_cast<double>(cy) + 0.25 * sy) * cell_;
          const double dx = std::max({lx - p.x, 0.0, p.x - (lx + 0.25 * cell_)});
          const double dy = std::max({ly - p.y, 0.0, p.y - (ly + 0.25 * cell_)});
          if (dx * dx + dy * dy <= r2) near_[f.first] |= 1u << (4 * sy + sx);
        }
      }
    }
  }
}

namespace {

SimdSwitch& simd_switch() {
  static SimdSwitch avx2{cpu_has_avx2()};
  return avx2;
}

}  // namespace

// Whether a point of bucket b's run lies within radius of the image p2 = (x, y, x, y)
// (vr2: radius^2 in every lane): the first four slots in two vectors, squared distances
// summed as norm2() sums them (x^2 + y^2: HADDPD), the slots beyond the run masked; a
// longer run's rest checked one by one.
__attribute__((target("avx2"), always_inline)) inline bool run_hit(const std::uint32_t* start, const double* pts,
                                                                   std::uint64_t b, __m256d p2, __m256d vr2) {
  // Valid slots of a run of n (lanes of the HADDPD result: slots 0, 2, 1, 3).
  static constexpr int kValid[5] = {0b0000, 0b0001, 0b0101, 0b0111, 0b1111};
  const std::uint32_t st = start[b], e = start[b + 1];
  __m256d d01 = _mm256_sub_pd(_mm256_loadu_pd(pts + 2 * static_cast<std::size_t>(st)), p2);
  __m256d d23 = _mm256_sub_pd(_mm256_loadu_pd(pts + 2 * static_cast<std::size_t>(st) + 4), p2);
  d01 = _mm256_mul_pd(d01, d01);
  d23 = _mm256_mul_pd(d23, d23);
  const __m256d d2 = _mm256_hadd_pd(d01, d23);  // slots 0, 2, 1, 3
  const std::uint32_t n = e - st;
  bool any = (_mm256_movemask_pd(_mm256_cmp_pd(d2, vr2, _CMP_LE_OQ)) & kValid[n < 4 ? n : 4]) != 0;
  if (n > 4) [[unlikely]] {
    const double x = _mm256_cvtsd_f64(p2), y = _mm256_cvtsd_f64(_mm256_permute_pd(p2, 1));
    const double r2 = _mm256_cvtsd_f64(vr2);
    for (std::uint32_t j = st + 4; j < e; ++j) {
      const Vec2 d = Vec2{pts[2 * static_cast<std::size_t>(j)], pts[2 * static_cast<std::size_t>(j) + 1]} - Vec2{x, y};
      any |= d.norm2() <= r2;
    }
  }
  return any;
}

bool GridIndex::simd_enabled() { return simd_switch().on(); }
bool GridIndex::set_simd(bool on) { return simd_switch().set(on); }

// The AVX2 path: four images per block, in one vector per coordinate (each lane the
// scalar expression's multiplies, then subtract or add, then add: no FMA in this
// target); their cell coordinates clamped as cell_x/cell_y clamp them (MAXPD/MINPD equal
// the ternaries for finite values, and -0 and +0 truncate alike; a NaN of a padding lane
// clamps to 0) and, on a small dense grid, truncated and combined into bucket indices in
// int32 lanes, and their sub-cells looked up in the masks; then run_hit for each image in
// a marked sub-cell (on grids without masks, for each image). With 8 (16) misses still
// allowed, two (four) blocks go together: one pass over their marked images.
__attribute__((target("avx2,popcnt"))) std::size_t GridIndex::test_images_avx2(const double* qx, const double* qy,
                                                                               std::size_t m, double c, double s,
                                                                               Vec2 t, double radius, int max_misses,
                                                                               int* hits, std::uint32_t* pos_tests,
                                                                               std::uint32_t* pos_hits) const {
  static_assert(kPad == 4);
  const double r2 = radius * radius;
  const __m256d vc = _mm256_set1_pd(c), vs = _mm256_set1_pd(s);
  const __m256d vtx = _mm256_set1_pd(t.x), vty = _mm256_set1_pd(t.y);
  const __m256d ox = _mm256_set1_pd(origin_.x), oy = _mm256_set1_pd(origin_.y), inv = _mm256_set1_pd(inv_);
  const __m256d zero = _mm256_setzero_pd(), mx = _mm256_set1_pd(max_x_), my = _mm256_set1_pd(max_y_);
  const __m256d vr2 = _mm256_set1_pd(r2);
  const __m128i width = _mm_set1_epi32(static_cast<std::int32_t>(small_dense_ ? width_ : 0));
  const __m256d four = _mm256_set1_pd(4.0);
  const bool masked = !near_.empty();
  const int* near = reinterpret_cast<const int*>(near_.data());
  const double* pts = &pts_[0].x;
  const std::uint32_t* start = start_.data();
  static constexpr int kAt[4] = {0, 4, 2, 6};  // image k's (x, y) in a block's xy (UNPCKLPD, UNPCKHPD)
  int misses = 0, found = 0;
  std::size_t b = 0;
  while (b < m) {
    // Blocks of this step: 2 or 4 when that many images remain and as many more misses
    // are allowed.
    int blocks = 1;
    while (masked && blocks < 4 && m - b >= 8 * static_cast<std::size_t>(blocks) && max_misses - misses >= 8 * blocks) {
      blocks *= 2;
    }
    alignas(32) double xy[32];
    alignas(16) std::uint32_t bk32[16];
    std::uint64_t bk[4];
    unsigned cand = 0;
    for (int h = 0; h < blocks; ++h) {
      const std::size_t o = b + 4 * static_cast<std::size_t>(h);
      const __m256d vqx = _mm256_loadu_pd(qx + o), vqy = _mm256_loadu_pd(qy + o);
      const __m256d px = _mm256_add_pd(_mm256_sub_pd(_mm256_mul_pd(vc, vqx), _mm256_mul_pd(vs, vqy)), vtx);
      const __m256d py = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(vs, vqx), _mm256_mul_pd(vc, vqy)), vty);
      const __m256d fx = _mm256_min_pd(_mm256_max_pd(_mm256_mul_pd(_mm256_sub_pd(px, ox), inv), zero), mx);
      const __m256d fy = _mm256_min_pd(_mm256_max_pd(_mm256_mul_pd(_mm256_sub_pd(py, oy), inv), zero), my);
      _mm256_store_pd(xy + 8 * h, _mm256_unpacklo_pd(px, py));      // x0 y0 x2 y2
      _mm256_store_pd(xy + 8 * h + 4, _mm256_unpackhi_pd(px, py));  // x1 y1 x3 y3
      if (masked) {
        const __m128i cx = _mm256_cvttpd_epi32(fx), cy = _mm256_cvttpd_epi32(fy);
        const __m128i b4 = _mm_add_epi32(_mm_mullo_epi32(cy, width), cx);
        // Sub-cell coordinates: fx - trunc(fx) is exact, and so is the product by 4.
        const __m128i sx = _mm256_cvttpd_epi32(_mm256_mul_pd(_mm256_sub_pd(fx, _mm256_cvtepi32_pd(cx)), four));
        const __m128i sy = _mm256_cvttpd_epi32(_mm256_mul_pd(_mm256_sub_pd(fy, _mm256_cvtepi32_pd(cy)), four));
        const __m128i bits = _mm_srlv_epi32(_mm_i32gather_epi32(near, b4, 4), _mm_add_epi32(_mm_slli_epi32(sy, 2), sx));
        cand |= static_cast<unsigned>(_mm_movemask_ps(_mm_castsi128_ps(_mm_slli_epi32(bits, 31)))) << (4 * h);
        _mm_store_si128(reinterpret_cast<__m128i*>(bk32 + 4 * h), b4);
      } else {
        if (small_dense_) {
          const __m128i b4 = _mm_add_epi32(_mm_mullo_epi32(_mm256_cvttpd_epi32(fy), width), _mm256_cvttpd_epi32(fx));
          _mm_store_si128(reinterpret_cast<__m128i*>(bk32), b4);
          for (int k = 0; k < 4; ++k) bk[k] = bk32[k];
        } else {
          alignas(32) double ax[4], ay[4];
          _mm256_store_pd(ax, fx);
          _mm256_store_pd(ay, fy);
          for (int k = 0; k < 4; ++k)
            bk[k] = bucket(static_cast<std::int64_t>(ax[k]), static_cast<std::int64_t>(ay[k]));
        }
        cand = 0b1111;
      }
    }
    unsigned hit = 0;
    while (cand) {
      const int k = __builtin_ctz(cand);
      cand &= cand - 1;
      const std::uint64_t bucket_k = masked ? bk32[k] : bk[k];
      const __m256d p2 = _mm256_broadcast_pd(reinterpret_cast<const __m128d*>(xy + 8 * (k >> 2) + kAt[k & 3]));
      hit |= static_cast<unsigned>(run_hit(start, pts, bucket_k, p2, vr2)) << k;
    }
    const std::size_t width_now = 4 * static_cast<std::size_t>(blocks);
    const unsigned lanes = m - b < width_now ? static_cast<unsigned>(m - b) : static_cast<unsigned>(width_now);
    const unsigned valid = (1u << lanes) - 1;
    hit &= valid;
    const unsigned miss = ~hit & valid;
    const int step_misses = __builtin_popcount(miss);
    unsigned last = lanes - 1;  // the last lane tested
    bool exit = false;
    if (misses + step_misses > max_misses) {
      // The early exit: at the (max_misses - misses + 1)-th miss of this step.
      unsigned rest = miss;
      for (int k = misses; k < max_misses; ++k) rest &= rest - 1;
      last = static_cast<unsigned>(__builtin_ctz(rest));
      hit &= (2u << last) - 1;
      exit = true;
    }
    if (pos_tests) {
      for (unsigned k = 0; k <= last; ++k) {
        pos_hits[b + k] += (hit >> k) & 1u;
        ++pos_tests[b + k];
      }
    }
    found += __builtin_popcount(hit);
    if (exit) {
      *hits += found;
      return b + last + 1;
    }
    misses += step_misses;
    b += width_now;
  }
  *hits += found;
  return m;
}

std::size_t GridIndex::test_images(const double* qx, const double* qy, std::size_t m, double c, double s, Vec2 t,
                                   double radius, int max_misses, int* hits, std::uint32_t* pos_tests,
                                   std::uint32_t* pos_hits) const {
  if (simd_enabled()) return test_images_avx2(qx, qy, m, c, s, t, radius, max_misses, hits, pos_tests, pos_hits);
  int misses = 0;
  std::size_t k = 0;
  while (k < m) {
    const bool hit = any_within({c * qx[k] - s * qy[k] + t.x, s * qx[k] + c * qy[k] + t.y}, radius);
    *hits += hit;
    misses += !hit;
    if (pos_tests) {
      pos_hits[k] += hit;
      ++pos_tests[k];
    }
    ++k;
    if (misses > max_misses) break;
  }
  return k;
}

int GridIndex::nearest(Vec2 p, double radius, double* d2) const {
  double best = radius * radius;
  int id = -1;
  const std::uint64_t b = bucket(cell_x(p.x), cell_y(p.y));
  for (std::uint32_t k = start_[b], e = start_[b + 1]; k < e; ++k) {
    const double d = (pts_[k] - p).norm2();
    const int i = static_cast<int>(ids_[k]);
    if (d < best || (d == best && (id < 0 || i < id))) {
      best = d;
      id = i;
    }
  }
  if (id >= 0 && d2) *d2 = best;
  return id;
}

}  // namespace amm
