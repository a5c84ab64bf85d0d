#include "perception/local_map.h"

#include <immintrin.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "core/cpu.h"
#include "matching/scan_registration.h"

namespace amm {

void FreeGrid::set(std::int64_t cx, std::int64_t cy) {
  // Arithmetic shifts and masks: tile = floor(c / 64), offset = c mod 64, for negatives too.
  const std::int64_t tx = cx >> 6, ty = cy >> 6;
  const std::int64_t k = key(tx, ty);
  if (k != last_key_) {
    last_ = &tiles_[k];
    last_key_ = k;
  }
  last_->rows[cy & 63] |= 1ULL << (cx & 63);
}

void FreeGrid::mark(Vec2 p) { set(cell_floor(p.x * inv_), cell_floor(p.y * inv_)); }

namespace {
// Samples of a ray of `length` (m) at 1 / inv spacing: s = 0, 1/inv, ... while s < length.
int sample_count(double length, double inv) { return length > 0 ? static_cast<int>(std::ceil(length * inv)) : 0; }
}  // namespace

void FreeGrid::mark_ray(Vec2 origin, Vec2 dir, double length) {
  // In cell units the samples are origin / res + i * dir, i = 0, 1, ... while i * res < length.
  const double ox = origin.x * inv_, oy = origin.y * inv_;
  const int samples = sample_count(length, inv_);
  for (int i = 0; i < samples; ++i) set(cell_floor(ox + dir.x * i), cell_floor(oy + dir.y * i));
}

namespace {

SimdSwitch& simd_switch() {
  static SimdSwitch avx2{cpu_has_avx2()};
  return avx2;
}

// mark_rays' dense window: rows of side_x 64-cell words from cell (cx0, cy0).
struct Window {
  std::uint64_t* rows;
  std::int64_t cx0, cy0, side_x;
  std::uint64_t width, height;  // in cells
};

}  // namespace

bool FreeGrid::simd_enabled() { return simd_switch().on(); }
bool FreeGrid::set_simd(bool on) { return simd_switch().set(on); }

// The samples of mark_rays' window with AVX2: four consecutive samples of a ray per
// vector, four rays a quarter turn apart in turn (their words differ, so the ORs into the
// bitmap do not wait on each other). Each lane does the portable path's arithmetic, in
// the same order and precision: v = o + d * i (a multiplication, then an addition: the
// target has no FMA, so nothing is contracted), the cell trunc(v + 2^40) - 2^40 (the
// offset floor; ROUNDPD toward zero is the truncation of a positive double), then the
// window offset, exact in doubles. A lane outside the window (which cannot happen for
// finite input) goes to `outside`, the portable path's own sample.
namespace {
template <class Outside>
__attribute__((target("avx2"))) void mark_window_avx2(const Window& w, double ox, double oy, const Vec2* dirs,
                                                      const double* lengths, int n, double inv, Outside&& outside) {
  const __m256d offset = _mm256_set1_pd(1099511627776.0);  // 2^40, as offset_floor
  const __m256d ox4 = _mm256_set1_pd(ox), oy4 = _mm256_set1_pd(oy);
  const __m256d cx0 = _mm256_set1_pd(static_cast<double>(w.cx0)), cy0 = _mm256_set1_pd(static_cast<double>(w.cy0));
  const __m128i width = _mm_set1_epi32(static_cast<int>(w.width)), height = _mm_set1_epi32(static_cast<int>(w.height));
  const __m128i side = _mm_set1_epi32(static_cast<int>(w.side_x));
  const int quarter = (n + 3) / 4;
  for (int k0 = 0; k0 < quarter; ++k0) {
    int lane[4], count[4], most = 0;
    __m256d dx[4], dy[4];
    for (int l = 0; l < 4; ++l) {
      lane[l] = k0 + l * quarter;
      count[l] = lane[l] < n ? sample_count(lengths[lane[l]], inv) : 0;
      most = std::max(most, count[l]);
      const Vec2 d = lane[l] < n ? dirs[lane[l]] : Vec2{};
      dx[l] = _mm256_set1_pd(d.x);
      dy[l] = _mm256_set1_pd(d.y);
    }
    alignas(16) std::int32_t word[4][4], bit[4][4];
    for (int i0 = 0; i0 < most; i0 += 4) {
      const __m256d iv = _mm256_set_pd(i0 + 3, i0 + 2, i0 + 1, i0);
      int bad = 0;
      for (int l = 0; l < 4; ++l) {
        const __m256d vx = _mm256_add_pd(ox4, _mm256_mul_pd(dx[l], iv));
        const __m256d vy = _mm256_add_pd(oy4, _mm256_mul_pd(dy[l], iv));
        const __m256d fx =
            _mm256_sub_pd(_mm256_round_pd(_mm256_add_pd(vx, offset), _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC), offset);
        const __m256d fy =
            _mm256_sub_pd(_mm256_round_pd(_mm256_add_pd(vy, offset), _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC), offset);
        // Window offsets: exact integers; a lane far outside converts to INT32_MIN.
        const __m128i lx = _mm256_cvttpd_epi32(_mm256_sub_pd(fx, cx0));
        const __m128i ly = _mm256_cvttpd_epi32(_mm256_sub_pd(fy, cy0));
        // 0 <= lx < width and 0 <= ly < height (as unsigned): max(lx, 0) == lx and lx < width.
        const __m128i in = _mm_and_si128(
            _mm_and_si128(_mm_cmpeq_epi32(_mm_max_epi32(lx, _mm_setzero_si128()), lx), _mm_cmplt_epi32(lx, width)),
            _mm_and_si128(_mm_cmpeq_epi32(_mm_max_epi32(ly, _mm_setzero_si128()), ly), _mm_cmplt_epi32(ly, height)));
        bad |= (_mm_movemask_ps(_mm_castsi128_ps(in)) ^ 0xf) << (4 * l);
        _mm_store_si128(reinterpret_cast<__m128i*>(word[l]),
                        _mm_add_epi32(_mm_mullo_epi32(ly, side), _mm_srli_epi32(lx, 6)));
        _mm_store_si128(reinterpret_cast<__m128i*>(bit[l]), _mm_and_si128(lx, _mm_set1_epi32(63)));
      }
      for (int j = 0; j < 4; ++j) {
        const int i = i0 + j;
        for (int l = 0; l < 4; ++l) {
          if (i >= count[l]) continue;
          if (bad >> (4 * l + j) & 1) {
            outside(dirs[lane[l]], i);
          } else {
            w.rows[word[l][j]] |= 1ULL << bit[l][j];
          }
        }
      }
    }
  }
}

}  // namespace

void FreeGrid::mark_rays(Vec2 origin, const Vec2* dirs, const double* lengths, int n) {
  double longest = 0;
  for (int k = 0; k < n; ++k) longest = std::max(longest, lengths[k]);
  // The tiles a sample can fall in: the square of half side `longest` (+2 cells for
  // rounding) around the origin. A window of more than 5 x 5 tiles (a sensor range of
  // more than ~2 tiles) takes the one-ray path.
  const double ox = origin.x * inv_, oy = origin.y * inv_;
  const double reach = longest * inv_ + 2.0;
  const std::int64_t tx0 = cell_floor(ox - reach) >> 6, tx1 = cell_floor(ox + reach) >> 6;
  const std::int64_t ty0 = cell_floor(oy - reach) >> 6, ty1 = cell_floor(oy + reach) >> 6;
  constexpr std::int64_t kMaxSide = 5;
  if (tx1 - tx0 >= kMaxSide || ty1 - ty0 >= kMaxSide) {
    for (int k = 0; k < n; ++k) mark_ray(origin, dirs[k], lengths[k]);
    return;
  }
  // Two passes: every sample sets its bit in a dense bitmap of the window, whose rows
  // are tile-aligned 64-cell words (no map lookup and no data-dependent branch per
  // sample); then each tile of the window that got a bit is ORed into the grid (created
  // only then, as one-ray marking would).
  const std::int64_t side_x = tx1 - tx0 + 1, side_y = ty1 - ty0 + 1;
  const std::int64_t cx0 = tx0 * 64, cy0 = ty0 * 64;
  thread_local std::vector<std::uint64_t> dense;
  dense.assign(static_cast<std::size_t>(side_x * side_y * 64), 0);
  std::uint64_t* const rows = dense.data();
  // Inside the window every sample is finite and far from cell_floor's clamps when the
  // origin and the directions are finite (checked once), so a plain offset floor gives
  // the same cells. Four rays a quarter turn apart are walked together: their words
  // differ, so the OR chains of consecutive samples (often one word) overlap.
  bool finite = std::fabs(ox) + reach < 5e11 && std::fabs(oy) + reach < 5e11;  // < 2^39 (kLimit)
  for (int k = 0; k < n && finite; ++k) finite = std::isfinite(dirs[k].x) && std::isfinite(dirs[k].y);
  const std::uint64_t width = static_cast<std::uint64_t>(side_x * 64), height = static_cast<std::uint64_t>(side_y * 64);
  auto mark_sample = [&](Vec2 dir, int i) {
    const double vx = ox + dir.x * i, vy = oy + dir.y * i;
    const std::int64_t cx = finite ? offset_floor(vx) : cell_floor(vx);
    const std::int64_t cy = finite ? offset_floor(vy) : cell_floor(vy);
    const std::int64_t lx = cx - cx0, ly = cy - cy0;
    if (static_cast<std::uint64_t>(lx) >= width ||
        static_cast<std::uint64_t>(ly) >= height) {  // cannot happen; stay exact
      set(cx, cy);
      return;
    }
    rows[ly * side_x + (lx >> 6)] |= 1ULL << (lx & 63);
  };
  auto samples_of = [&](int k) { return sample_count(lengths[k], inv_); };
  if (finite && simd_enabled()) {
    Window w{rows, cx0, cy0, side_x, width, height};
    mark_window_avx2(w, ox, oy, dirs, lengths, n, inv_, [&](Vec2 dir, int i) { mark_sample(dir, i); });
  } else {
    const int quarter = (n + 3) / 4;
    for (int k0 = 0; k0 < quarter; ++k0) {
      int lane[4], count[4], most = 0;
      for (int l = 0; l < 4; ++l) {
        lane[l] = k0 + l * quarter;
        count[l] = lane[l] < n ? samples_of(lane[l]) : 0;
        most = std::max(most, count[l]);
      }
      for (int i = 0; i < most; ++i) {
        for (int l = 0; l < 4; ++l) {
          if (i < count[l]) mark_sample(dirs[lane[l]], i);
        }
      }
    }
  }
  for (std::int64_t wy = 0; wy < side_y; ++wy) {
    for (std::int64_t wx = 0; wx < side_x; ++wx) {
      std::uint64_t any = 0;
      for (std::int64_t r = 0; r < 64; ++r) any |= rows[(wy * 64 + r) * side_x + wx];
      if (!any) continue;
      Tile& tile = tiles_[key(tx0 + wx, ty0 + wy)];
      for (std::int64_t r = 0; r < 64; ++r) tile.rows[r] |= rows[(wy * 64 + r) * side_x + wx];
    }
  }
}

bool FreeGrid::is_free(Vec2 p) const {
  const std::int64_t cx = cell_floor(p.x * inv_), cy = cell_floor(p.y * inv_);
  const std::int64_t tx = cx >> 6, ty = cy >> 6;
  const auto it = tiles_.find(key(tx, ty));
  if (it == tiles_.end()) return false;
  return (it->second.rows[cy & 63] >> (cx & 63)) & 1ULL;
}

bool FreeGrid::Reader::is_free(Vec2 p) {
  const std::int64_t cx = cell_floor(p.x * g_.inv_), cy = cell_floor(p.y * g_.inv_);
  const std::int64_t k = key(cx >> 6, cy >> 6);
  if (k != key_) {
    const auto it = g_.tiles_.find(k);
    tile_ = it == g_.tiles_.end() ? nullptr : &it->second;
    key_ = k;
  }
  return tile_ && ((tile_->rows[cy & 63] >> (cx & 63)) & 1ULL);
}

std::size_t FreeGrid::count() const {
  std::size_t n = 0;
  for (const auto& [k, tile] : tiles_) {
    for (std::uint64_t r : tile.rows) n += static_cast<std::size_t>(__builtin_popcountll(r));
  }
  return n;
}

const char* registration_name(Registration r) { return r == Registration::ScanToMap ? "scan_to_map" : "none"; }

void LocalMapDef::validate() const {
  check_positive(merge_radius, "local_map.merge_radius");
  check_positive(cluster_gap, "local_map.cluster_gap");
  check_positive(free_resolution, "local_map.free_resolution");
  check_positive(pole_radius, "local_map.pole_radius");
  if (registration != Registration::None && registration != Registration::ScanToMap)
    fail_def("local_map.registration", "is not a registration");
  check_positive(registration_sigma, "local_map.registration_sigma");
  odometry.validate();
}

LocalMap::LocalMap(const LocalMapDef& def) : def_(validated(def)), free_(def.free_resolution) {}

void LocalMap::clear() {
  landmarks_.clear();
  by_cell_.clear();
  free_.clear();
  robot_ = last_odometry_ = Pose2{};
  have_scan_ = false;
  scans_ = 0;
  last_estimates_.clear();
  registration_ = RegistrationResult{};
}

namespace {
// floor(v) as an integer, saturated to +-2^40 (and NaN to -2^40): a merge cell index
// never overflows, whatever the odometry drifted to.
std::int64_t merge_cell(double v) {
  constexpr double kLimit = 1099511627776.0;  // 2^40
  v = v >= -kLimit ? v : -kLimit;
  v = v <= kLimit ? v : kLimit;
  return static_cast<std::int64_t>(std::floor(v));
}
}  // namespace

std::int64_t LocalMap::cell_key(Vec2 p) const {
  const std::int64_t cx = merge_cell(p.x / def_.merge_radius), cy = merge_cell(p.y / def_.merge_radius);
  return static_cast<std::int64_t>((static_cast<std::uint64_t>(cx) << 32) ^
                                   (static_cast<std::uint64_t>(cy) & 0xffffffff));
}

int LocalMap::nearest(Vec2 p) const {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < landmarks_.size(); ++i) {
    const double d = (landmarks_[i].pos - p).norm2();
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

void LocalMap::add_estimate(Vec2 p, int hits) {
  // The merge partner is the nearest landmark within merge_radius: search the 3x3 cells.
  const std::int64_t cx = merge_cell(p.x / def_.merge_radius), cy = merge_cell(p.y / def_.merge_radius);
  int best = -1;
  double best_d = def_.merge_radius * def_.merge_radius;
  for (std::int64_t dx = -1; dx <= 1; ++dx) {
    for (std::int64_t dy = -1; dy <= 1; ++dy) {
      const auto it = by_cell_.find(static_cast<std::int64_t>((static_cast<std::uint64_t>(cx + dx) << 32) ^
                                                              (static_cast<std::uint64_t>(cy + dy) & 0xffffffff)));
      if (it == by_cell_.end()) continue;
      for (const int id : it->second) {
        const double d = (landmarks_[static_cast<std::size_t>(id)].pos - p).norm2();
        if (d <= best_d && (best < 0 || d < best_d || id < best)) {
          best_d = d;
          best = id;
        }
      }
    }
  }
  if (best < 0) {
    by_cell_[cell_key(p)].push_back(static_cast<int>(landmarks_.size()));
    landmarks_.push_back({p, hits, scans_});
    return;
  }
  Landmark& l = landmarks_[static_cast<std::size_t>(best)];
  const std::int64_t old_key = cell_key(l.pos);
  const double w = static_cast<double>(hits) / (l.hits + hits);
  l.pos = l.pos + (p - l.pos) * w;
  l.hits += hits;
  l.seen = scans_;
  const std::int64_t new_key = cell_key(l.pos);
  if (new_key != old_key) {
    auto& ids = by_cell_[old_key];
    for (std::size_t i = 0; i < ids.size(); ++i) {
      if (ids[i] == best) {
        ids.erase(ids.begin() + static_cast<std::ptrdiff_t>(i));
        break;
      }
    }
    by_cell_[new_key].push_back(best);
  }
}

namespace {

// Ray directions and end points of a scan taken at `pose`, in the frame `pose` is given
// in: two trig calls and a rotation recurrence (drift ~1e-13 over 360 rays).
void ray_geometry(const Scan& scan, const Pose2& pose, std::vector<Vec2>& dirs, std::vector<Vec2>& ends) {
  const int n = scan.rays();
  dirs.resize(static_cast<std::size_t>(n));
  ends.resize(static_cast<std::size_t>(n));
  const double c1 = std::cos(scan.resolution), s1 = std::sin(scan.resolution);
  Vec2 dir{std::cos(pose.theta), std::sin(pose.theta)};
  for (int k = 0; k < n; ++k) {
    dirs[static_cast<std::size_t>(k)] = dir;
    const double r = scan.range[static_cast<std::size_t>(k)];
    ends[static_cast<std::size_t>(k)] = pose.p + dir * r;
    dir = {dir.x * c1 - dir.y * s1, dir.x * s1 + dir.y * c1};
  }
}

// The positive part: runs of adjacent hit rays whose end points are close form one pole.
void cluster_poles(const Scan& scan, const Pose2& pose, const std::vector<Vec2>& ends, const LocalMapDef& def,
                   std::vector<PoleEstimate>& out) {
  out.clear();
  const int n = scan.rays();
  const bool full = std::fabs(n * scan.resolution - 2.0 * M_PI) < 1e-9;
  auto is_hit = [&](int k) { return scan.hit(k); };
  // Start a run walk at a ray that does not continue a run from its predecessor, so a
  // run across ray 0 (full circle) is not split.
  int start = 0;
  if (full) {
    for (start = 0; start < n; ++start) {
      const int prev = (start + n - 1) % n;
      if (!is_hit(start) || !is_hit(prev) ||
          (ends[static_cast<std::size_t>(start)] - ends[static_cast<std::size_t>(prev)]).norm() > def.cluster_gap) {
        break;
      }
    }
    if (start == n) start = 0;  // every ray hits one ring of poles: start anywhere
  }
  // A run's centre: with two or more hits, the circle of the known radius through the
  // run's first and last end points, on the far side of their chord (exact without
  // noise); with one hit, the end point pushed back by the radius along the ray.
  int count = 0, first = -1, last = -1;
  auto flush = [&] {
    if (count == 0) return;
    const double r = def.pole_radius;
    const Vec2 e1 = ends[static_cast<std::size_t>(first)], e2 = ends[static_cast<std::size_t>(last)];
    Vec2 centre;
    const Vec2 chord = e2 - e1;
    const double half = 0.5 * chord.norm();
    if (count >= 2 && half > 1e-9 && half < r) {
      const Vec2 mid = (e1 + e2) * 0.5;
      Vec2 normal{-chord.y / (2 * half), chord.x / (2 * half)};
      if ((mid - pose.p).dot(normal) < 0) normal = normal * -1.0;
      centre = mid + normal * std::sqrt(r * r - half * half);
    } else {
      // One hit (or a chord no circle of radius r spans: noise): along the middle ray.
      const Vec2 mean = (e1 + e2) * 0.5;
      const Vec2 d = mean - pose.p;
      const double dn = d.norm();
      centre = dn > 0 ? mean + d * (r / dn) : mean;
    }
    out.push_back({centre, count});
    count = 0;
  };
  int prev_k = -1;
  for (int i = 0; i < n; ++i) {
    const int k = full ? (start + i) % n : i;
    if (!is_hit(k)) {
      flush();
      prev_k = -1;
      continue;
    }
    const Vec2 e = ends[static_cast<std::size_t>(k)];
    if (prev_k >= 0 && (e - ends[static_cast<std::size_t>(prev_k)]).norm() > def.cluster_gap) flush();
    if (count == 0) first = k;
    last = k;
    ++count;
    prev_k = k;
  }
  flush();
}

}  // namespace

void LocalMap::estimate_poles(const Scan& scan, const Pose2& pose, std::vector<PoleEstimate>& out) const {
  thread_local std::vector<Vec2> dirs, ends;
  ray_geometry(scan, pose, dirs, ends);
  cluster_poles(scan, pose, ends, def_, out);
}

Pose2 LocalMap::register_scan(const Scan& scan, const Pose2& odometry) {
  registration_ = RegistrationResult{};
  // A noise-free odometry model is exact: the pose is the odometry's (then robot_ is the
  // odometry pose at every scan, as under none).
  if (!have_scan_ || (def_.odometry.translation_noise <= 0 && def_.odometry.rotation_noise_deg <= 0)) return odometry;
  // The odometry increment since the last scan, applied to the corrected pose.
  const Pose2 increment{last_odometry_.inverse_apply(odometry.p), wrap_angle(odometry.theta - last_odometry_.theta)};
  const Pose2 predicted = robot_.compose(increment);
  const double sigma_t = def_.odometry.translation_noise * increment.p.norm();
  const double sigma_r = deg2rad(def_.odometry.rotation_noise_deg);
  const double sigma_m = def_.registration_sigma;
  thread_local std::vector<PoleEstimate> found;
  thread_local std::vector<Vec2> estimates, near;
  estimate_poles(scan, Pose2{}, found);
  estimates.clear();
  for (const PoleEstimate& e : found) estimates.push_back(e.pos);
  // The landmarks an estimate's gate can reach.
  const double lever = scan.max_range * sigma_r;
  const double reach = scan.max_range + kGateSigmas * std::sqrt(sigma_t * sigma_t + lever * lever + sigma_m * sigma_m);
  near.clear();
  for (const Landmark& l : landmarks_) {
    if ((l.pos - predicted.p).norm2() <= reach * reach) near.push_back(l.pos);
  }
  const ScanRegistration fit = register_scan_to_map(estimates, near, predicted, sigma_t, sigma_r, sigma_m);
  registration_.registered = true;
  registration_.estimates = static_cast<int>(estimates.size());
  registration_.inliers = fit.inliers;
  return fit.pose;
}

void LocalMap::add_scan(const Scan& scan, const Pose2& odometry) {
  const Pose2 pose = def_.registration == Registration::ScanToMap ? register_scan(scan, odometry) : odometry;
  robot_ = pose;
  last_odometry_ = odometry;
  have_scan_ = true;
  ++scans_;

  const int n = scan.rays();
  thread_local std::vector<Vec2> dirs, ends;
  ray_geometry(scan, pose, dirs, ends);

  // Negative part: sample each valid ray every free_resolution up to (not including) the
  // last cell before its end point.
  const double step = def_.free_resolution;
  thread_local std::vector<double> swept;
  swept.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double r = scan.range[static_cast<std::size_t>(k)];
    swept[static_cast<std::size_t>(k)] = !scan.valid[static_cast<std::size_t>(k)] ? 0.0 : scan.hit(k) ? r - step : r;
  }
  free_.mark_rays(pose.p, dirs.data(), swept.data(), n);

  thread_local std::vector<PoleEstimate> estimates;
  cluster_poles(scan, pose, ends, def_, estimates);
  last_estimates_.clear();
  for (const PoleEstimate& e : estimates) {
    add_estimate(e.pos, e.hits);
    last_estimates_.push_back(pose.inverse_apply(e.pos));
  }
}

}  // namespace amm
