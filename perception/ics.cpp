#include "perception/ics.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/def_check.h"

namespace amm {

const char* ics_mode_name(IcsMode m) {
  switch (m) {
    case IcsMode::None: return "none";
    case IcsMode::Axis: return "axis";
    case IcsMode::AxisOrigin: return "axis+origin";
  }
  return "?";
}

const char* ics_sign_name(IcsSign s) { return s == IcsSign::SparseSide ? "sparse_side" : "heading"; }

const char* ics_axis_rule_name(IcsAxisRule r) { return r == IcsAxisRule::Robust ? "robust" : "entropy"; }

void IcsDef::validate() const {
  if (mode != IcsMode::None && mode != IcsMode::Axis && mode != IcsMode::AxisOrigin)
    fail_def("ics.mode", "is not a mode");
  if (sign != IcsSign::Heading && sign != IcsSign::SparseSide) fail_def("ics.sign", "is not a sign");
  if (axis_rule != IcsAxisRule::Entropy && axis_rule != IcsAxisRule::Robust) fail_def("ics.axis_rule", "is not a rule");
  check_positive(axis_step_deg, 180, "ics.axis_step_deg");
  check_positive(bin_size, "ics.bin_size");
  check_at_least(origin_snap, 0, "ics.origin_snap");
  check_positive(range, "ics.range");
  check_at_least(entropy_tolerance, 0, "ics.entropy_tolerance");
  check_closed(bin_phases, 1, 16, "ics.bin_phases");
}

// Axis search (docs/DESIGN.md "ICS axis"; how it is made fast: docs/PERFORMANCE.md,
// "Perception per step"). The result equals the obvious loop over every angle bit for
// bit (tests/perception/perception_test.cpp keeps that loop and compares): the speed comes
// from computing exact entropies only for the angles that can matter, and from cheaper
// exact entropies, never from approximating one.
namespace {

// Everything one search needs, reused between calls on the same thread.
struct AxisSearch {
  int steps = 0;
  double step_deg = 0;
  std::vector<double> cos_t, sin_t;  // direction table, rebuilt when the step changes
  std::vector<double> clogc;         // c log c for c = 0, 1, ..., grown on demand
  std::vector<double> xs, ys;        // points relative to the centre
  std::vector<double> lo, hi;        // per angle: smallest / largest projection (sub-bins)
  std::vector<double> var, bound, entropy, least;
  std::vector<unsigned char> known;  // entropy[s] computed
  std::vector<int> counts;

  void prepare(int new_steps, double new_step_deg, std::size_t n) {
    if (steps != new_steps || step_deg != new_step_deg) {
      steps = new_steps;
      step_deg = new_step_deg;
      cos_t.resize(static_cast<std::size_t>(steps));
      sin_t.resize(static_cast<std::size_t>(steps));
      for (int s = 0; s < steps; ++s) {
        cos_t[static_cast<std::size_t>(s)] = std::cos(deg2rad(s * step_deg));
        sin_t[static_cast<std::size_t>(s)] = std::sin(deg2rad(s * step_deg));
      }
    }
    for (std::size_t c = clogc.size(); c <= n; ++c) {
      clogc.push_back(c ? static_cast<double>(c) * std::log(static_cast<double>(c)) : 0.0);
    }
    xs.resize(n);
    ys.resize(n);
    const auto S = static_cast<std::size_t>(steps);
    lo.resize(S);
    hi.resize(S);
    var.resize(S);
    bound.resize(S);
    entropy.resize(S);
    known.assign(S, 0);
  }
};

// Sum over the bins of phase p of c log c, for every phase (acc[p]), from the sub-bin
// counts: counts[0..P-1] are zero padding, window q (P <= q < used) holds the sub-bins
// q-P+1..q and belongs to phase (q - P) mod P. Adds in the order of the plain sliding
// window (the padding's zero terms left out: adding +0.0 to +0.0 changes nothing).
template <int P>
void window_sums(const int* counts, std::size_t used, const double* clogc, double* acc_out) {
  double acc[P] = {};
  int w = 0;
  std::size_t q = P;
  for (; q + P <= used; q += P) {
    for (int p = 0; p < P; ++p) {
      w += counts[q + static_cast<std::size_t>(p)] - counts[q + static_cast<std::size_t>(p) - P];
      acc[p] += clogc[w];
    }
  }
  for (int p = 0; q < used; ++q, ++p) {
    w += counts[q] - counts[q - P];
    acc[p] += clogc[w];
  }
  for (int p = 0; p < P; ++p) acc_out[p] = acc[p];
}

void window_sums_any(const int* counts, std::size_t used, std::size_t P, const double* clogc, double* acc) {
  for (std::size_t p = 0; p < P; ++p) acc[p] = 0;
  int w = 0;
  for (std::size_t q = P, phase = 0; q < used; ++q) {
    w += counts[q] - counts[q - P];
    acc[phase] += clogc[static_cast<std::size_t>(w)];
    if (++phase == P) phase = 0;
  }
}

// lo[s] / hi[s] = min / max over i of (x_i cos_s + y_i sin_s) * scale, with min and max
// as `v < lo ? v : lo` and `hi < v ? v : hi` (what the lanes of MINPD / MAXPD do).
void projection_ranges_scalar(const double* xs, const double* ys, std::size_t n, const double* cs, const double* sn,
                              std::size_t S, double scale, double* lo, double* hi) {
  for (std::size_t s = 0; s < S; ++s) {
    double l = 1e300, h = -1e300;
    for (std::size_t i = 0; i < n; ++i) {
      const double v = (xs[i] * cs[s] + ys[i] * sn[s]) * scale;
      l = v < l ? v : l;
      h = h < v ? v : h;
    }
    lo[s] = l;
    hi[s] = h;
  }
}

#if defined(__x86_64__) || defined(__i386__)
// 2L angles at a time in two registers of L doubles, written once with GCC's vector
// extensions and compiled for SSE2 (L = 2, part of every x86-64 CPU) and AVX (L = 4, for
// CPUs that have it, chosen at run time; the default build has no -march=native). The
// lanes do the scalar code's arithmetic: the same products and sums in the same order
// (no FMA: ISO C++ mode does not contract), min and max as the same comparisons (what
// MINPD / MAXPD do). Returns how many angles it did; the caller finishes the rest.
typedef double DoubleX2 __attribute__((vector_size(16)));
typedef double DoubleX4 __attribute__((vector_size(32)));

template <class V, int L>
[[gnu::always_inline]] inline std::size_t projection_ranges_lanes(const double* xs, const double* ys, std::size_t n,
                                                                  const double* cs, const double* sn, std::size_t S,
                                                                  double scale, double* lo, double* hi) {
  static_assert(sizeof(V) == L * sizeof(double));
  std::size_t s = 0;
  for (; s + 2 * L <= S; s += 2 * L) {
    V c0, c1, s0, s1;
    __builtin_memcpy(&c0, cs + s, sizeof(V));
    __builtin_memcpy(&c1, cs + s + L, sizeof(V));
    __builtin_memcpy(&s0, sn + s, sizeof(V));
    __builtin_memcpy(&s1, sn + s + L, sizeof(V));
    V l0, h0;
    for (int k = 0; k < L; ++k) {
      l0[k] = 1e300;
      h0[k] = -1e300;
    }
    V l1 = l0, h1 = h0;
    for (std::size_t i = 0; i < n; ++i) {
      V x, y;  // broadcasts (what _mm*_set1_pd does; "V{} + xs[i]" would add a +0.0)
      for (int k = 0; k < L; ++k) {
        x[k] = xs[i];
        y[k] = ys[i];
      }
      const V v0 = (x * c0 + y * s0) * scale;
      const V v1 = (x * c1 + y * s1) * scale;
      l0 = v0 < l0 ? v0 : l0;
      l1 = v1 < l1 ? v1 : l1;
      h0 = h0 < v0 ? v0 : h0;
      h1 = h1 < v1 ? v1 : h1;
    }
    __builtin_memcpy(lo + s, &l0, sizeof(V));
    __builtin_memcpy(lo + s + L, &l1, sizeof(V));
    __builtin_memcpy(hi + s, &h0, sizeof(V));
    __builtin_memcpy(hi + s + L, &h1, sizeof(V));
  }
  return s;
}

void projection_ranges_sse2(const double* xs, const double* ys, std::size_t n, const double* cs, const double* sn,
                            std::size_t S, double scale, double* lo, double* hi) {
  const std::size_t s = projection_ranges_lanes<DoubleX2, 2>(xs, ys, n, cs, sn, S, scale, lo, hi);
  projection_ranges_scalar(xs, ys, n, cs + s, sn + s, S - s, scale, lo + s, hi + s);
}

__attribute__((target("avx"))) void projection_ranges_avx(const double* xs, const double* ys, std::size_t n,
                                                          const double* cs, const double* sn, std::size_t S,
                                                          double scale, double* lo, double* hi) {
  const std::size_t s = projection_ranges_lanes<DoubleX4, 4>(xs, ys, n, cs, sn, S, scale, lo, hi);
  projection_ranges_sse2(xs, ys, n, cs + s, sn + s, S - s, scale, lo + s, hi + s);
}
#endif

void projection_ranges(const double* xs, const double* ys, std::size_t n, const double* cs, const double* sn,
                       std::size_t S, double scale, double* lo, double* hi) {
#if defined(__x86_64__) || defined(__i386__)
  static const bool avx = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx") != 0;
  }();
  if (avx) return projection_ranges_avx(xs, ys, n, cs, sn, S, scale, lo, hi);
  return projection_ranges_sse2(xs, ys, n, cs, sn, S, scale, lo, hi);
#else
  return projection_ranges_scalar(xs, ys, n, cs, sn, S, scale, lo, hi);
#endif
}

}  // namespace

double max_entropy_axis(const std::vector<Vec2>& points, Vec2 center, const IcsDef& def) {
  const std::size_t n = points.size();
  if (n < 2) return -1;
  const int steps = std::max(1, static_cast<int>(std::lround(180.0 / def.axis_step_deg)));
  const int phases = std::max(1, def.bin_phases);
  thread_local AxisSearch a;
  a.prepare(steps, def.axis_step_deg, n);
  const SecondMoments m = centered_points(points, center, a.xs.data(), a.ys.data());
  const double sxx = m.sxx, sxy = m.sxy, syy = m.syy;
  // H = log n - (1/(n P)) sum over phases and bins of c log c.
  const double scale = phases / def.bin_size;  // coordinates in sub-bins
  const double log_n = std::log(static_cast<double>(n));
  const auto S = static_cast<std::size_t>(steps);
  const auto P = static_cast<std::size_t>(phases);
  const double* cos_t = a.cos_t.data();
  const double* sin_t = a.sin_t.data();
  double* lo = a.lo.data();
  double* hi = a.hi.data();

  // 1. Every angle's projection range, the same arithmetic as the exact pass below (so
  //    the same lo and hi; SIMD lanes do the same IEEE multiplications, additions, min
  //    and max as the scalar code, and ISO C++ mode does not contract to FMA).
  projection_ranges(a.xs.data(), a.ys.data(), n, cos_t, sin_t, S, scale, lo, hi);
  // 2. An upper bound of each angle's entropy from its range alone: phase p has at most
  //    B_p = ceil((top - p) / P) + 1 occupied bins (top = the largest sub-bin), and
  //    spreading n points as evenly as possible over B bins minimizes the sum of c log c
  //    (it is convex). The margin covers the rounding of both sums.
  constexpr double kMargin = 1e-9;
  a.least.resize(n);  // least[B]: the smallest sum of c log c of n points in B < n bins
  for (std::size_t bins = 1; bins < n; ++bins) {
    const std::size_t q = n / bins, r = n % bins;
    a.least[bins] = static_cast<double>(bins - r) * a.clogc[q] + (r ? static_cast<double>(r) * a.clogc[q + 1] : 0.0);
  }
  for (std::size_t s = 0; s < S; ++s) {
    // With top = k P + b: phases p < b have k + 2 bins, the others k + 1.
    const auto top = static_cast<std::size_t>(hi[s] - lo[s]);
    const std::size_t k = top / P, b = top % P;
    double least = 0;  // a bin count of n or more: every count can be 0 or 1, c log c = 0
    if (k + 2 < n) least += static_cast<double>(b) * a.least[k + 2];
    if (k + 1 < n) least += static_cast<double>(P - b) * a.least[k + 1];
    a.bound[s] = log_n - least / (static_cast<double>(n) * phases) + kMargin;
    const double c = cos_t[s], si = sin_t[s];
    a.var[s] = sxx * c * c + 2 * sxy * c * si + syy * si * si;
  }
  // The exact entropy of one angle (the plain sub-bin histogram and sliding window).
  auto exact = [&](std::size_t s) -> double {
    if (a.known[s]) return a.entropy[s];
    const double c = cos_t[s], si = sin_t[s], l = lo[s];
    const std::size_t used = static_cast<std::size_t>(hi[s] - l) + 1 + 2 * P;
    if (a.counts.size() < used) a.counts.resize(used);
    int* counts = a.counts.data();
    std::fill(counts, counts + used, 0);
    for (std::size_t i = 0; i < n; ++i) {
      const double v = (a.xs[i] * c + a.ys[i] * si) * scale;
      ++counts[static_cast<std::size_t>(static_cast<int>(v - l)) + P];
    }
    double acc[16];
    switch (phases) {
      case 1: window_sums<1>(counts, used, a.clogc.data(), acc); break;
      case 2: window_sums<2>(counts, used, a.clogc.data(), acc); break;
      case 3: window_sums<3>(counts, used, a.clogc.data(), acc); break;
      case 4: window_sums<4>(counts, used, a.clogc.data(), acc); break;
      default: window_sums_any(counts, used, P, a.clogc.data(), acc); break;
    }
    double sum = 0;
    for (std::size_t p = 0; p < P; ++p) sum += acc[p];
    a.known[s] = 1;
    return a.entropy[s] = log_n - sum / (static_cast<double>(n) * phases);
  };

  // 3. Candidates: angles whose entropy is within the tolerance of the maximum. The
  //    maximum is pinned down only as far as a question needs: h_lo = the largest entropy
  //    computed so far, h_hi = the larger of h_lo and the largest bound among the angles
  //    not computed, so h_lo <= h_max <= h_hi. An entropy below h_lo - tol is out, one
  //    at or above h_hi - tol is in (rounding is monotone, so these are the plain rule's
  //    answers against h_max - tol); otherwise the uncomputed angle of largest bound is
  //    computed and the question asked again.
  // The uncomputed angles in a max-heap by bound (building it is linear; most calls
  // pop only a few).
  thread_local std::vector<std::pair<double, std::uint32_t>> heap;
  heap.resize(S);
  for (std::size_t s = 0; s < S; ++s) heap[s] = {a.bound[s], static_cast<std::uint32_t>(s)};
  std::make_heap(heap.begin(), heap.end());
  double h_lo = -std::numeric_limits<double>::infinity();
  auto entropy_of = [&](std::size_t s) {
    const double e = exact(s);
    h_lo = std::max(h_lo, e);
    return e;
  };
  auto h_hi = [&] {
    while (!heap.empty() && a.known[heap.front().second]) {
      std::pop_heap(heap.begin(), heap.end());
      heap.pop_back();
    }
    return heap.empty() ? h_lo : std::max(h_lo, heap.front().first);
  };
  const double tol = def.entropy_tolerance;
  auto candidate = [&](std::size_t s) {
    if (a.bound[s] < h_lo - tol) return false;
    const double e = entropy_of(s);
    for (;;) {
      if (e < h_lo - tol) return false;
      if (!(e < h_hi() - tol)) return true;
      entropy_of(heap.front().second);  // h_hi() > h_lo: an uncomputed angle is left
    }
  };

  // 4. The winner of the plain rule "scan the angles in order; a candidate whose variance
  //    exceeds the best so far by the relative slack replaces it". Fast path: the
  //    candidate V* of largest variance (first of exact equals) wins outright when no
  //    angle before it has a variance within 1e-9 of V* (then nothing before it can stop
  //    its update, and nothing after it can beat V* by the slack). Otherwise, replay the
  //    rule, asking for an entropy only where a candidate would change the best.
  int best = -1;
  {
    thread_local std::vector<unsigned char> rejected;
    rejected.assign(S, 0);
    for (;;) {
      std::size_t top = S;
      for (std::size_t s = 0; s < S; ++s) {
        if (!rejected[s] && (top == S || a.var[s] > a.var[top])) top = s;
      }
      if (top == S) break;  // no candidate at all cannot happen (the maximum is one)
      if (!candidate(top)) {
        rejected[top] = 1;
        continue;
      }
      const double v_star = a.var[top];
      bool near_tie = !(v_star > 1e-9);
      for (std::size_t s = 0; s < top && !near_tie; ++s) near_tie = a.var[s] >= v_star * (1 - 1e-9) - 1e-14;
      if (!near_tie) best = static_cast<int>(top);
      break;
    }
  }
  if (best < 0) {
    double best_var = -1;
    best = 0;
    for (std::size_t s = 0; s < S; ++s) {
      const double v = a.var[s];
      if (!(v > best_var * (1 + 1e-12) + 1e-15)) continue;
      if (!candidate(s)) continue;
      best_var = v;
      best = static_cast<int>(s);
    }
  }
  return refined_axis(deg2rad(best * def.axis_step_deg), m, def);
}

SecondMoments centered_points(const std::vector<Vec2>& points, Vec2 center, double* xs, double* ys) {
  const std::size_t n = points.size();
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) {
    xs[i] = points[i].x - center.x;
    ys[i] = points[i].y - center.y;
    mx += xs[i];
    my += ys[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  SecondMoments m;
  for (std::size_t i = 0; i < n; ++i) {
    m.sxx += (xs[i] - mx) * (xs[i] - mx);
    m.sxy += (xs[i] - mx) * (ys[i] - my);
    m.syy += (ys[i] - my) * (ys[i] - my);
  }
  return m;
}

// Sub-step refinement: the landmarks' principal direction, when it lies within a step of
// the winner, replaces it, so the axis turns exactly with the robot instead of snapping
// to the odometry frame's 1-degree lattice.
double refined_axis(double chosen, const SecondMoments& m, const IcsDef& def) {
  if (def.refine_axis && m.sxx + m.syy > 0) {
    double pca = 0.5 * std::atan2(2 * m.sxy, m.sxx - m.syy);
    if (pca < 0) pca += M_PI;
    double d = std::fabs(pca - chosen);
    d = std::min(d, M_PI - d);
    if (d <= deg2rad(def.axis_step_deg)) return pca;
  }
  return chosen;
}

double axis_from_entropies(const std::vector<double>& entropy, const SecondMoments& m, const IcsDef& def) {
  const double h_max = *std::max_element(entropy.begin(), entropy.end());
  double best_var = -1;
  int best = 0;
  for (std::size_t s = 0; s < entropy.size(); ++s) {
    if (entropy[s] < h_max - def.entropy_tolerance) continue;
    const double angle = deg2rad(static_cast<double>(s) * def.axis_step_deg);
    const double c = std::cos(angle), si = std::sin(angle);
    const double var = m.sxx * c * c + 2 * m.sxy * c * si + m.syy * si * si;
    if (var > best_var * (1 + 1e-12) + 1e-15) {
      best_var = var;
      best = static_cast<int>(s);
    }
  }
  return refined_axis(deg2rad(best * def.axis_step_deg), m, def);
}

std::vector<std::size_t> dominant_line(const std::vector<Vec2>& points) {
  const std::size_t n = points.size();
  const double tol = robust_inlier_distance, min_pair2 = robust_min_pair * robust_min_pair;
  std::size_t best = 0;
  Vec2 best_at, best_u;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const Vec2 d = points[j] - points[i];
      const double len2 = d.norm2();
      if (len2 < min_pair2) continue;
      const Vec2 u = d * (1.0 / std::sqrt(len2));
      // Count the points within tol of the line; stop once it cannot beat the best.
      const std::size_t max_missed = n - (best + 1);  // best < n: the pair itself is on it
      std::size_t count = 0, missed = 0;
      for (std::size_t k = 0; k < n && missed <= max_missed; ++k) {
        const Vec2 r = points[k] - points[i];
        if (std::fabs(u.x * r.y - u.y * r.x) <= tol) {
          ++count;
        } else {
          ++missed;
        }
      }
      if (missed <= max_missed && count > best) {
        best = count;
        best_at = points[i];
        best_u = u;
      }
    }
  }
  std::vector<std::size_t> on_line;
  if (best < static_cast<std::size_t>(robust_min_inliers)) return on_line;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 r = points[k] - best_at;
    if (std::fabs(best_u.x * r.y - best_u.y * r.x) <= tol) on_line.push_back(k);
  }
  return on_line;
}

namespace {

// The averaged entropy of one angle written plainly (the definition of the promise:
// sub-bin j = floor(projection - smallest), bin k of phase p holds the sub-bins
// p + (k-1)P + 1 .. p + kP).
double plain_entropy(const std::vector<double>& xs, const std::vector<double>& ys, double angle, const IcsDef& def) {
  const std::size_t n = xs.size();
  const int P = std::max(1, def.bin_phases);
  const double scale = P / def.bin_size, c = std::cos(angle), si = std::sin(angle);
  std::vector<double> proj(n);
  double lo = 1e300;
  for (std::size_t i = 0; i < n; ++i) {
    proj[i] = (xs[i] * c + ys[i] * si) * scale;
    lo = std::min(lo, proj[i]);
  }
  std::vector<int> sub(n);
  int top = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sub[i] = static_cast<int>(proj[i] - lo);
    top = std::max(top, sub[i]);
  }
  double sum = 0;
  std::vector<int> counts;
  for (int p = 0; p < P; ++p) {
    counts.assign(static_cast<std::size_t>(top / P + 2), 0);
    for (std::size_t i = 0; i < n; ++i) ++counts[static_cast<std::size_t>((sub[i] + P - 1 - p) / P)];
    for (int k : counts) sum += k ? k * std::log(static_cast<double>(k)) : 0.0;
  }
  return std::log(static_cast<double>(n)) - sum / (static_cast<double>(n) * P);
}

}  // namespace

double robust_entropy_axis(const std::vector<Vec2>& points, Vec2 center, const IcsDef& def) {
  if (points.size() < 2) return -1;
  const std::vector<std::size_t> idx = dominant_line(points);
  if (idx.empty()) return max_entropy_axis(points, center, def);
  std::vector<Vec2> edge;
  for (std::size_t k : idx) edge.push_back(points[k]);
  std::vector<double> xs(edge.size()), ys(edge.size());
  const SecondMoments m = centered_points(edge, center, xs.data(), ys.data());
  double coarse = 0.5 * std::atan2(2 * m.sxy, m.sxx - m.syy);  // the edge's direction
  if (coarse < 0) coarse += M_PI;
  // The entropy rule (candidates within the tolerance of the largest entropy, the largest
  // variance of them, refined) over the lattice angles within the window.
  const int steps = std::max(1, static_cast<int>(std::lround(180.0 / def.axis_step_deg)));
  auto off = [&](double a) {
    const double d = std::fabs(a - coarse);
    return std::min(d, M_PI - d);
  };
  std::vector<int> window;
  int nearest = 0;
  for (int s = 0; s < steps; ++s) {
    const double a = deg2rad(s * def.axis_step_deg);
    if (off(a) <= deg2rad(robust_window_deg)) window.push_back(s);
    if (off(a) < off(deg2rad(nearest * def.axis_step_deg))) nearest = s;
  }
  if (window.empty()) window.push_back(nearest);  // a step wider than the window
  std::vector<double> entropy(window.size());
  for (std::size_t w = 0; w < window.size(); ++w)
    entropy[w] = plain_entropy(xs, ys, deg2rad(window[w] * def.axis_step_deg), def);
  const double h_max = *std::max_element(entropy.begin(), entropy.end());
  double best_var = -1;
  int best = window[0];
  for (std::size_t w = 0; w < window.size(); ++w) {
    if (entropy[w] < h_max - def.entropy_tolerance) continue;
    const double a = deg2rad(window[w] * def.axis_step_deg);
    const double c = std::cos(a), si = std::sin(a);
    const double var = m.sxx * c * c + 2 * m.sxy * c * si + m.syy * si * si;
    if (var > best_var * (1 + 1e-12) + 1e-15) {
      best_var = var;
      best = window[w];
    }
  }
  return refined_axis(deg2rad(best * def.axis_step_deg), m, def);
}

Pose2 compute_ics(const LocalMap& map, const Pose2& robot, const IcsDef& def, AxisFinder find_axis) {
  if (def.mode == IcsMode::None) return robot;
  if (!find_axis) find_axis = def.axis_rule == IcsAxisRule::Robust ? robust_entropy_axis : max_entropy_axis;
  Pose2 frame = robot;
  if (def.mode == IcsMode::AxisOrigin) {
    const int n = map.nearest(robot.p);
    if (n >= 0 && (map.landmarks()[static_cast<std::size_t>(n)].pos - robot.p).norm() <= def.origin_snap) {
      frame.p = map.landmarks()[static_cast<std::size_t>(n)].pos;
    }
  }
  std::vector<Vec2> near;
  const double r2 = def.range * def.range;
  for (const Landmark& l : map.landmarks()) {
    if ((l.pos - robot.p).norm2() <= r2) near.push_back(l.pos);
  }
  // Histogram bins are measured from the origin, so a snapped origin fixes them too.
  const double axis = find_axis(near, frame.p, def);
  if (axis >= 0) {
    // Of axis and axis + 180, the one closer to the heading ...
    const double diff = wrap_angle(axis - robot.theta);
    bool flip = std::fabs(diff) > M_PI / 2;
    if (def.sign == IcsSign::SparseSide) {
      // ... or the one toward which fewer landmarks lie (docs/DESIGN.md, "ICS sign").
      const Vec2 d{std::cos(axis), std::sin(axis)};
      long balance = 0;  // landmarks ahead along d minus those behind
      for (const Landmark& l : map.landmarks()) {
        const double along = (l.pos - frame.p).dot(d);
        balance += along > 0 ? 1 : along < 0 ? -1 : 0;
      }
      if (balance != 0) flip = balance > 0;
    }
    frame.theta = flip ? wrap_angle(axis + M_PI) : wrap_angle(axis);
  }
  return frame;
}

}  // namespace amm
