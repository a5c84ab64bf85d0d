#include "matching/map_matcher.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <string>

#include "core/text.h"
#include "matching/rigid_fit.h"

namespace amm {

namespace {

constexpr double kMaxCoordinate = 1e9;  // m; keeps every grid cell index well defined

void check_point(Vec2 p, const char* what, std::size_t i) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
    throw LocalizeError(std::string(what) + " landmark " + std::to_string(i) + " has a non-finite coordinate");
  }
  if (std::fabs(p.x) > kMaxCoordinate || std::fabs(p.y) > kMaxCoordinate) {
    throw LocalizeError(std::string(what) + " landmark " + std::to_string(i) +
                        " is too far from the origin (|v| <= 1e9 m)");
  }
}

[[noreturn]] void bad(const char* field, const std::string& rule, double got) {
  throw LocalizeError(std::string("localization.ransac.") + field + " must be " + rule + " (got " +
                      format_fixed(got, 6) + ")");
}

}  // namespace

void validate(const RansacDef& d) {
  // (At least 1 mm: with coordinates up to 1e9 m every grid cell index stays exact.)
  if (!(d.inlier_radius >= 1e-3 && d.inlier_radius <= 100)) bad("inlier_radius", "in [0.001, 100]", d.inlier_radius);
  if (!(d.max_pair_length > 0) || !std::isfinite(d.max_pair_length)) bad("max_pair_length", "> 0", d.max_pair_length);
  if (!(d.min_pair_length > 0) || !(d.min_pair_length <= d.max_pair_length)) {
    bad("min_pair_length", "> 0 and <= max_pair_length", d.min_pair_length);
  }
  if (!(d.pair_tolerance >= 0) || !(d.pair_tolerance <= d.inlier_radius)) {
    bad("pair_tolerance", ">= 0 and <= inlier_radius", d.pair_tolerance);
  }
  if (d.max_pairs < 1) bad("max_pairs", ">= 1", static_cast<double>(d.max_pairs));
  if (d.max_iterations < 1) bad("max_iterations", ">= 1", d.max_iterations);
  if (!(d.stop_score >= 0 && d.stop_score <= 1)) bad("stop_score", "in [0, 1]", d.stop_score);
  if (!(d.confidence > 0 && d.confidence < 1)) bad("confidence", "in (0, 1)", d.confidence);
  if (d.refine_iterations < 0 || d.refine_iterations > 100)
    bad("refine_iterations", "in [0, 100]", d.refine_iterations);
  if (d.max_hypotheses < 1 || d.max_hypotheses > 1000) bad("max_hypotheses", "in [1, 1000]", d.max_hypotheses);
  if (!(d.min_score >= 0 && d.min_score <= 1)) bad("min_score", "in [0, 1]", d.min_score);
  if (!(d.relative_score >= 0 && d.relative_score <= 1)) bad("relative_score", "in [0, 1]", d.relative_score);
  if (d.score_slack < 0) bad("score_slack", ">= 0", d.score_slack);
  if (!(d.merge_distance >= 0) || !std::isfinite(d.merge_distance)) bad("merge_distance", ">= 0", d.merge_distance);
  if (!(d.merge_angle_deg >= 0 && d.merge_angle_deg <= 180)) bad("merge_angle_deg", "in [0, 180]", d.merge_angle_deg);
}

std::vector<Vec2> pole_positions(const PoleMap& map) {
  std::vector<Vec2> out;
  out.reserve(map.size());
  for (const Pole& p : map.poles) out.push_back(p.pos());
  return out;
}

// ---------------------------------------------------------------------------------
// MapMatcher

MapMatcher::MapMatcher(std::vector<Vec2> map, const RansacDef& def) : def_(def), map_(std::move(map)) {
  validate(def_);
  if (map_.empty()) throw LocalizeError("the map has no landmarks");
  if (map_.size() > 0x7fffffffu) throw LocalizeError("the map has too many landmarks");
  for (std::size_t i = 0; i < map_.size(); ++i) check_point(map_[i], "map", i);
  // Each landmark filed under the cells within the inlier radius of it: an inlier
  // lookup reads one cell.
  grid_ = GridIndex(map_, 4.0 * def_.inlier_radius, def_.inlier_radius);

  const double lo = std::max(0.0, def_.min_pair_length - def_.pair_tolerance);
  const double hi = def_.max_pair_length + def_.pair_tolerance;
  const GridIndex coarse(map_, hi);
  pairs_.reserve(std::min<std::size_t>(def_.max_pairs, 16 * map_.size()));
  for (std::size_t i = 0; i < map_.size(); ++i) {
    coarse.for_each_within(map_[i], hi, [&](int j, Vec2 q) {
      if (static_cast<std::size_t>(j) <= i) return;
      const double len = (q - map_[i]).norm();
      if (len < lo) return;
      if (pairs_.size() >= def_.max_pairs) {
        throw LocalizeError("the map has more than localization.ransac.max_pairs = " + std::to_string(def_.max_pairs) +
                            " landmark pairs shorter than " + format_fixed(hi, 2) +
                            " m; lower localization.ransac.max_pair_length");
      }
      const Vec2 u = (q - map_[i]) * (1.0 / len);
      pairs_.push_back({static_cast<float>(len), static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j),
                        static_cast<float>(u.x), static_cast<float>(u.y)});
    });
  }
  std::sort(pairs_.begin(), pairs_.end(), [](const MapPair& x, const MapPair& y) {
    if (x.length != y.length) return x.length < y.length;
    return x.a != y.a ? x.a < y.a : x.b < y.b;
  });
}

std::span<const MapPair> MapMatcher::pairs_near(double length) const {
  const float lo = static_cast<float>(length - def_.pair_tolerance);
  const float hi = static_cast<float>(length + def_.pair_tolerance);
  const auto b =
      std::lower_bound(pairs_.begin(), pairs_.end(), lo, [](const MapPair& p, float v) { return p.length < v; });
  const auto e = std::upper_bound(b, pairs_.end(), hi, [](float v, const MapPair& p) { return v < p.length; });
  return {b, e};
}

PoseHypothesis MapMatcher::evaluate(const Pose2& pose, const std::vector<Vec2>& local) const {
  PoseHypothesis h;
  h.pose = {pose.p, wrap_angle(pose.theta)};
  const double c = std::cos(h.pose.theta), s = std::sin(h.pose.theta);
  double sum = 0;
  for (const Vec2& l : local) {
    const Vec2 p{c * l.x - s * l.y + h.pose.p.x, s * l.x + c * l.y + h.pose.p.y};
    double d2 = 0;
    if (nearest(p, &d2) >= 0) {
      ++h.inliers;
      sum += d2;
    }
  }
  h.score = local.empty() ? 0.0 : static_cast<double>(h.inliers) / static_cast<double>(local.size());
  h.rms = h.inliers ? std::sqrt(sum / h.inliers) : 0.0;
  return h;
}

PoseHypothesis MapMatcher::refine(const Pose2& pose, const std::vector<Vec2>& local) const {
  PoseHypothesis cur = evaluate(pose, local);
  std::vector<Vec2> from, to;
  for (int pass = 0; pass < def_.refine_iterations; ++pass) {
    from.clear();
    to.clear();
    const double c = std::cos(cur.pose.theta), s = std::sin(cur.pose.theta);
    for (const Vec2& l : local) {
      const int j = nearest({c * l.x - s * l.y + cur.pose.p.x, s * l.x + c * l.y + cur.pose.p.y});
      if (j < 0) continue;
      from.push_back(l);
      to.push_back(map_[static_cast<std::size_t>(j)]);
    }
    const std::optional<Pose2> fit = fit_rigid_2d(from, to);
    if (!fit) break;
    const PoseHypothesis next = evaluate(*fit, local);
    // Keep a pass only if it is strictly better: more inliers, or as many closer.
    if (next.inliers < cur.inliers || (next.inliers == cur.inliers && !(next.rms < cur.rms))) break;
    cur = next;
  }
  return cur;
}

// ---------------------------------------------------------------------------------
// HypothesisSearch

namespace {
std::atomic<bool>& reference_switch() {
  static std::atomic<bool> on{false};
  return on;
}
}  // namespace

bool HypothesisSearch::reference_scoring() { return reference_switch().load(std::memory_order_relaxed); }
bool HypothesisSearch::set_reference_scoring(bool on) { return reference_switch().exchange(on); }

HypothesisSearch::HypothesisSearch(const MapMatcher& matcher, const std::vector<Vec2>& local, int floor)
    : m_(matcher),
      local_(local),
      blocks_(!reference_scoring() && GridIndex::simd_enabled() && matcher.grid().sub_cell_masks()) {
  const RansacDef& d = m_.def();
  const std::size_t n = local_.size();
  for (std::size_t i = 0; i < n; ++i) check_point(local_[i], "local", i);
  capacity_ = d.max_hypotheses;
  min_inliers_ = std::max(static_cast<int>(std::ceil(d.min_score * static_cast<double>(n) - 1e-9)), floor);
  relative_ = d.relative_score;
  slack_ = d.score_slack;
  merge_d2_ = d.merge_distance * d.merge_distance;
  merge_cos_ = std::cos(deg2rad(d.merge_angle_deg));
  for (const Vec2& p : local_) centroid_ = centroid_ + p;
  if (n) centroid_ = centroid_ * (1.0 / static_cast<double>(n));

  // Usable local pairs, found through a grid (O(n k), not O(n^2), for large local maps).
  const GridIndex near(local_, d.max_pair_length);
  const double lo2 = d.min_pair_length * d.min_pair_length;
  for (std::size_t i = 0; i < n; ++i) {
    near.for_each_within(local_[i], d.max_pair_length, [&](int j, Vec2 q) {
      if (static_cast<std::size_t>(j) > i && (q - local_[i]).norm2() >= lo2) {
        local_pairs_.emplace_back(static_cast<int>(i), j);
      }
    });
  }
  std::sort(local_pairs_.begin(), local_pairs_.end());

  // The first test order, until hit rates are known: isolated landmarks first (in
  // repetitive structure, such as poles along a road, a wrong placement still lands
  // most landmarks near some pole; isolated ones it misses), then far from the centroid
  // (a wrong rotation shows there soonest).
  order_.resize(n);
  prior_.resize(n);
  std::vector<double> iso(n, 1e300), r2(n);
  const GridIndex close(local_, 2.0);
  for (std::size_t i = 0; i < n; ++i) {
    order_[i] = static_cast<int>(i);
    r2[i] = (local_[i] - centroid_).norm2();
    close.for_each_within(local_[i], 2.0, [&](int j, Vec2 q) {
      if (static_cast<std::size_t>(j) != i) iso[i] = std::min(iso[i], (q - local_[i]).norm2());
    });
  }
  std::stable_sort(order_.begin(), order_.end(),
                   [&](int a, int b) { return iso[a] != iso[b] ? iso[a] > iso[b] : r2[a] > r2[b]; });
  for (std::size_t r = 0; r < n; ++r) prior_[static_cast<std::size_t>(order_[r])] = static_cast<int>(r);
  k_tests_.assign(n, 0);
  k_hits_.assign(n, 0);
  others_.reserve(n);
  qx_.reserve(n + 4);
  qy_.reserve(n + 4);
  update_bounds();
}

void HypothesisSearch::update_bounds() {
  if (static_cast<int>(list_.size()) < capacity_) {
    threshold_ = min_inliers_;
  } else {
    int worst = list_[0].inliers;
    for (const Raw& r : list_) worst = std::min(worst, r.inliers);
    threshold_ = std::max(min_inliers_, worst + 1);
  }
  best_ = 0;
  for (const Raw& r : list_) best_ = std::max(best_, r.inliers);
  threshold_ = std::max(threshold_, contender_floor(best_));
}

int HypothesisSearch::contender_floor(int best) const {
  // Contenders: within relative_score of the best, or at most score_slack short of it.
  return std::min(static_cast<int>(std::ceil(relative_ * best - 1e-9)), best - slack_);
}

void HypothesisSearch::reorder() {
  // Fold the last pair's hit counts in, then test the landmarks that hypotheses hit
  // least often first. Every hypothesis spends its allowance of misses on them at
  // once (outliers, and true landmarks in distinctive places), so the wrong ones are
  // dropped after a few lookups. The order never changes which hypotheses are kept.
  for (std::size_t pos = 0; pos < others_.size(); ++pos) {
    const std::size_t k = static_cast<std::size_t>(others_[pos].k);
    k_tests_[k] += pos_tests_[pos];
    k_hits_[k] += pos_hits_[pos];
  }
  const std::size_t n = local_.size();
  std::vector<std::pair<double, int>> key(n);
  for (std::size_t k = 0; k < n; ++k) {
    // A weak prior of 1/2 (4 pseudo-tests) keeps rarely tested landmarks from
    // jumping the queue on one miss; ties keep the isolated-first order.
    const double rate = (static_cast<double>(k_hits_[k]) + 2.0) / (static_cast<double>(k_tests_[k]) + 4.0);
    key[k] = {rate, prior_[k]};
  }
  std::vector<int> idx(n);
  for (std::size_t k = 0; k < n; ++k) idx[k] = static_cast<int>(k);
  std::sort(idx.begin(), idx.end(),
            [&](int a, int b) { return key[static_cast<std::size_t>(a)] < key[static_cast<std::size_t>(b)]; });
  order_ = std::move(idx);
}

void HypothesisSearch::try_pair(int i, int j) {
  const Vec2 a = local_[static_cast<std::size_t>(i)], b = local_[static_cast<std::size_t>(j)];
  const Vec2 ab = b - a;
  const double len = ab.norm();
  if (!(len > 0)) return;
  const Vec2 ul = ab * (1.0 / len);
  const Vec2 ml = (a + b) * 0.5;
  if (tried_ > 0) reorder();
  // The other landmarks, relative to the pair's midpoint, in test order.
  others_.clear();
  for (int k : order_) {
    if (k != i && k != j) others_.push_back({local_[static_cast<std::size_t>(k)] - ml, k});
  }
  if (blocks_) {
    qx_.clear();
    qy_.clear();
    for (const Test& t : others_) {
      qx_.push_back(t.q.x);
      qy_.push_back(t.q.y);
    }
    while (qx_.size() % 4 != 0 || qx_.empty()) {  // test_images reads whole blocks
      qx_.push_back(0);
      qy_.push_back(0);
    }
  }
  pos_tests_.assign(others_.size(), 0);
  pos_hits_.assign(others_.size(), 0);
  scan_pairs(ul, ml, len);
}

void HypothesisSearch::scan_pairs(Vec2 ul, Vec2 ml, double len) {
  const std::vector<Vec2>& map = m_.map();
  for (const MapPair& mp : m_.pairs_near(len)) {
    const Vec2 mm = (map[mp.a] + map[mp.b]) * 0.5;
    const double c = ul.x * mp.ux + ul.y * mp.uy;  // cos of the rotation taking ul to u
    const double s = ul.x * mp.uy - ul.y * mp.ux;  // sin
    // Hit counts (for the test order) from one hypothesis in 8 are plenty.
    if ((tried_ & 7) == 0) {
      consider<true>(c, s, ml, mm);    // i -> a, j -> b
      consider<true>(-c, -s, ml, mm);  // i -> b, j -> a
    } else {
      consider<false>(c, s, ml, mm);
      consider<false>(-c, -s, ml, mm);
    }
  }
}

template <bool kRecord>
void HypothesisSearch::consider(double c, double s, Vec2 ml, Vec2 mm) {
  if (!blocks_) {
    consider_reference<kRecord>(c, s, ml, mm);
    return;
  }
  ++tried_;
  const int n = static_cast<int>(local_.size());
  // As consider_reference, through GridIndex::test_images (with AVX2 four landmarks at
  // a time: no branch between a block's lookups), which finds the early exit inside the
  // block that holds it, so the tests counted and the hits recorded are the reference's.
  int inliers = 2;
  const int allowed_misses = n - std::max(threshold_, 2);
  if (allowed_misses < 0) return;
  const std::size_t tested =
      m_.grid().test_images(qx_.data(), qy_.data(), others_.size(), c, s, mm, m_.def().inlier_radius, allowed_misses,
                            &inliers, kRecord ? pos_tests_.data() : nullptr, kRecord ? pos_hits_.data() : nullptr);
  tests_ += tested;
  if (static_cast<int>(tested) - (inliers - 2) > allowed_misses) return;
  const double tx = mm.x - (c * ml.x - s * ml.y), ty = mm.y - (s * ml.x + c * ml.y);
  insert({c, s, tx, ty, c * centroid_.x - s * centroid_.y + tx, s * centroid_.x + c * centroid_.y + ty, inliers});
}

template <bool kRecord>
void HypothesisSearch::consider_reference(double c, double s, Vec2 ml, Vec2 mm) {
  ++tried_;
  const int n = static_cast<int>(local_.size());
  // The pair itself: each end lies within pair_tolerance / 2 <= inlier_radius of its
  // map landmark, so both are inliers.
  int inliers = 2;
  // More misses than this and the hypothesis cannot enter the list: stop scoring it.
  const int allowed_misses = n - std::max(threshold_, 2);
  if (allowed_misses < 0) return;
  int misses = 0;
  std::size_t tested = 0;
  const std::size_t m = others_.size();
  while (tested < m) {
    const Vec2 q = others_[tested].q;
    const Vec2 p{c * q.x - s * q.y + mm.x, s * q.x + c * q.y + mm.y};
    // Branch-free bookkeeping: whether a landmark hits is a coin flip for the CPU.
    const bool hit = m_.is_inlier(p);
    inliers += hit;
    misses += !hit;
    if constexpr (kRecord) {
      pos_hits_[tested] += hit;
      ++pos_tests_[tested];
    }
    ++tested;
    if (misses > allowed_misses) break;
  }
  tests_ += tested;
  if (misses > allowed_misses) return;
  const double tx = mm.x - (c * ml.x - s * ml.y), ty = mm.y - (s * ml.x + c * ml.y);
  insert({c, s, tx, ty, c * centroid_.x - s * centroid_.y + tx, s * centroid_.x + c * centroid_.y + ty, inliers});
}

void HypothesisSearch::insert(const Raw& h) {
  if (h.inliers < threshold_) return;
  // The same hypothesis already kept? The best such one stands for it.
  int same = -1;
  for (std::size_t k = 0; k < list_.size(); ++k) {
    const Raw& e = list_[k];
    const double dx = e.ix - h.ix, dy = e.iy - h.iy;
    if (dx * dx + dy * dy <= merge_d2_ && e.c * h.c + e.s * h.s >= merge_cos_) {
      if (same < 0 || e.inliers > list_[static_cast<std::size_t>(same)].inliers) same = static_cast<int>(k);
    }
  }
  if (same >= 0) {
    if (h.inliers > list_[static_cast<std::size_t>(same)].inliers) list_[static_cast<std::size_t>(same)] = h;
  } else if (static_cast<int>(list_.size()) < capacity_) {
    list_.push_back(h);
  } else {
    // Replace the (first) worst; h beats it since h.inliers >= threshold_ = worst + 1.
    std::size_t w = 0;
    for (std::size_t k = 1; k < list_.size(); ++k) {
      if (list_[k].inliers < list_[w].inliers) w = k;
    }
    list_[w] = h;
  }
  update_bounds();
}

std::vector<PoseHypothesis> HypothesisSearch::finish() const {
  std::vector<PoseHypothesis> all;
  all.reserve(list_.size());
  for (const Raw& r : list_) {
    // Re-normalise (c, s): the raw rotation came from float-length pairs.
    const Pose2 raw{{r.tx, r.ty}, std::atan2(r.s, r.c)};
    all.push_back(m_.refine(raw, local_));
  }
  return rank_hypotheses(std::move(all), local_, m_.def());
}

int contender_floor(const RansacDef& d, int best, std::size_t n) {
  const int min_inliers = static_cast<int>(std::ceil(d.min_score * static_cast<double>(n) - 1e-9));
  const int contender = std::min(static_cast<int>(std::ceil(d.relative_score * best - 1e-9)), best - d.score_slack);
  return std::max(min_inliers, contender);
}

std::vector<PoseHypothesis> rank_hypotheses(std::vector<PoseHypothesis> all, const std::vector<Vec2>& local,
                                            const RansacDef& d) {
  std::sort(all.begin(), all.end(), [](const PoseHypothesis& a, const PoseHypothesis& b) {
    if (a.inliers != b.inliers) return a.inliers > b.inliers;
    if (a.rms != b.rms) return a.rms < b.rms;
    if (a.pose.p.x != b.pose.p.x) return a.pose.p.x < b.pose.p.x;
    if (a.pose.p.y != b.pose.p.y) return a.pose.p.y < b.pose.p.y;
    return a.pose.theta < b.pose.theta;
  });
  Vec2 centroid;
  for (const Vec2& p : local) centroid = centroid + p;
  if (!local.empty()) centroid = centroid * (1.0 / static_cast<double>(local.size()));
  const double merge_d2 = d.merge_distance * d.merge_distance;
  const double merge_cos = std::cos(deg2rad(d.merge_angle_deg));
  std::vector<PoseHypothesis> out;
  const int floor = all.empty() ? 0 : contender_floor(d, all[0].inliers, local.size());
  for (const PoseHypothesis& h : all) {
    if (h.inliers < floor || h.inliers == 0) continue;
    const Vec2 img = h.pose.apply(centroid);
    bool dup = false;
    for (const PoseHypothesis& k : out) {
      if ((k.pose.apply(centroid) - img).norm2() <= merge_d2 && std::cos(k.pose.theta - h.pose.theta) >= merge_cos) {
        dup = true;
        break;
      }
    }
    if (!dup) out.push_back(h);
  }
  return out;
}

}  // namespace amm
