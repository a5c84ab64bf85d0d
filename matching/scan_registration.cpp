#include "matching/scan_registration.h"

#include <cmath>
#include <limits>

namespace amm {

namespace {

struct Correspondence {
  int i, j;  // estimate, landmark
};

// The landmark nearest to q within sqrt(r2), or -1.
int nearest_within(const std::vector<Vec2>& landmarks, Vec2 q, double r2) {
  int best = -1;
  double best_d = r2;
  for (std::size_t j = 0; j < landmarks.size(); ++j) {
    const double d = (landmarks[j] - q).norm2();
    if (d <= best_d) {
      if (best < 0 || d < best_d) best = static_cast<int>(j);
      best_d = d;
    }
  }
  return best;
}

// Estimates with a landmark within sqrt(r2) of their image; stops (returning a value
// below `need`) as soon as `need` can no longer be reached.
int count_inliers(const std::vector<Vec2>& estimates, const std::vector<Vec2>& landmarks, const Pose2& pose, double r2,
                  int need = 0) {
  int n = 0, left = static_cast<int>(estimates.size());
  for (const Vec2& p : estimates) {
    if (n + left < need) return n;
    --left;
    const Vec2 q = pose.apply(p);
    for (const Vec2& l : landmarks) {
      if ((l - q).norm2() <= r2) {
        ++n;
        break;
      }
    }
  }
  return n;
}

// Solves A x = b for a symmetric positive definite 3 x 3 A (Gaussian elimination with
// partial pivoting); false when A is singular.
bool solve3(double A[3][3], double b[3], double x[3]) {
  for (int c = 0; c < 3; ++c) {
    int piv = c;
    for (int r = c + 1; r < 3; ++r) {
      if (std::fabs(A[r][c]) > std::fabs(A[piv][c])) piv = r;
    }
    if (std::fabs(A[piv][c]) < 1e-300) return false;
    if (piv != c) {
      for (int k = 0; k < 3; ++k) std::swap(A[c][k], A[piv][k]);
      std::swap(b[c], b[piv]);
    }
    for (int r = c + 1; r < 3; ++r) {
      const double f = A[r][c] / A[c][c];
      for (int k = c; k < 3; ++k) A[r][k] -= f * A[c][k];
      b[r] -= f * b[c];
    }
  }
  for (int r = 2; r >= 0; --r) {
    double v = b[r];
    for (int k = r + 1; k < 3; ++k) v -= A[r][k] * x[k];
    x[r] = v / A[r][r];
  }
  return true;
}

}  // namespace

ScanRegistration register_scan_to_map(const std::vector<Vec2>& estimates, const std::vector<Vec2>& landmarks,
                                      const Pose2& predicted, double sigma_t, double sigma_r, double sigma_m) {
  ScanRegistration out;
  out.pose = predicted;
  if ((sigma_t <= 0 && sigma_r <= 0) || estimates.empty() || landmarks.empty()) return out;
  const bool free_t = sigma_t > 0, free_r = sigma_r > 0;
  const double inlier_r2 = std::pow(kInlierSigmas * sigma_m, 2);

  // 1. Association: every landmark within the gate of each estimate's predicted image.
  std::vector<Correspondence> cands;
  for (std::size_t i = 0; i < estimates.size(); ++i) {
    const Vec2 q = predicted.apply(estimates[i]);
    const double lever = estimates[i].norm() * sigma_r;
    const double gate2 = kGateSigmas * kGateSigmas * (sigma_t * sigma_t + lever * lever + sigma_m * sigma_m);
    for (std::size_t j = 0; j < landmarks.size(); ++j) {
      if ((landmarks[j] - q).norm2() <= gate2) cands.push_back({static_cast<int>(i), static_cast<int>(j)});
    }
  }
  if (cands.empty()) return out;

  // 2. Consensus over the hypotheses the correspondences imply.
  auto mahalanobis2 = [&](const Pose2& h) {
    double m = 0;
    if (free_t) m += (h.p - predicted.p).norm2() / (sigma_t * sigma_t);
    if (free_r) m += std::pow(wrap_angle(h.theta - predicted.theta) / sigma_r, 2);
    return m;
  };
  Pose2 best = predicted;
  int best_inliers = count_inliers(estimates, landmarks, predicted, inlier_r2);
  double best_m2 = 0;
  out.tried = 1;
  auto consider = [&](const Pose2& h) {
    const double m2 = mahalanobis2(h);
    if (!(m2 <= kGateSigmas * kGateSigmas)) return;
    ++out.tried;
    // Only a hypothesis with as many inliers as the best can replace it.
    const int n = count_inliers(estimates, landmarks, h, inlier_r2, best_inliers);
    if (n > best_inliers || (n == best_inliers && m2 < best_m2)) {
      best = h;
      best_inliers = n;
      best_m2 = m2;
    }
  };
  for (const Correspondence& c : cands) {
    const Vec2 p = estimates[static_cast<std::size_t>(c.i)], l = landmarks[static_cast<std::size_t>(c.j)];
    if (free_t) {
      // The translation that makes this correspondence exact, the heading predicted.
      consider({predicted.p + (l - predicted.apply(p)), predicted.theta});
    } else if (free_r) {
      // A pure turn: the heading that points the estimate at the landmark.
      const Vec2 want = l - predicted.p, have = rotate(p, predicted.theta);
      if (want.norm2() > 0 && have.norm2() > 0) {
        const double d = std::atan2(have.x * want.y - have.y * want.x, have.dot(want));
        consider({predicted.p, wrap_angle(predicted.theta + d)});
      }
    }
  }
  // Pairs fix the heading too; they are tried unless a single correspondence already
  // explains kEnoughFraction of the estimates.
  const bool enough = best_inliers >= kEnoughFraction * static_cast<double>(estimates.size());
  if (free_t && free_r && !enough) {
    const double tol = kGateSigmas * sigma_m;
    int pairs = 0;
    for (std::size_t a = 0; a < cands.size() && pairs < kMaxPairHypotheses; ++a) {
      for (std::size_t b = a + 1; b < cands.size() && pairs < kMaxPairHypotheses; ++b) {
        const Correspondence& u = cands[a];
        const Correspondence& v = cands[b];
        if (u.i == v.i || u.j == v.j) continue;
        const Vec2 dp = estimates[static_cast<std::size_t>(v.i)] - estimates[static_cast<std::size_t>(u.i)];
        const Vec2 dl = landmarks[static_cast<std::size_t>(v.j)] - landmarks[static_cast<std::size_t>(u.j)];
        if (std::fabs(dp.norm() - dl.norm()) > tol || dp.norm2() == 0) continue;
        ++pairs;
        const double theta = std::atan2(dp.x * dl.y - dp.y * dl.x, dp.dot(dl));
        const Vec2 pm = (estimates[static_cast<std::size_t>(u.i)] + estimates[static_cast<std::size_t>(v.i)]) * 0.5;
        const Vec2 lm = (landmarks[static_cast<std::size_t>(u.j)] + landmarks[static_cast<std::size_t>(v.j)]) * 0.5;
        consider({lm - rotate(pm, theta), wrap_angle(theta)});
      }
    }
  }
  if (best_inliers == 0) return out;

  // 3. Gauss-Newton with the prior, on the inliers of the current estimate.
  double x[3] = {best.p.x, best.p.y, best.theta};
  const double wt = free_t ? 1.0 / (sigma_t * sigma_t) : 0.0, wr = free_r ? 1.0 / (sigma_r * sigma_r) : 0.0;
  const double wm = 1.0 / (sigma_m * sigma_m);
  for (int iter = 0; iter < kRefineIterations; ++iter) {
    double A[3][3] = {{wt, 0, 0}, {0, wt, 0}, {0, 0, wr}};
    double b[3] = {-wt * (x[0] - predicted.p.x), -wt * (x[1] - predicted.p.y),
                   -wr * wrap_angle(x[2] - predicted.theta)};
    const Pose2 cur{{x[0], x[1]}, x[2]};
    int used = 0;
    for (const Vec2& p : estimates) {
      const Vec2 rp = rotate(p, cur.theta);
      const Vec2 q = cur.p + rp;
      const int j = nearest_within(landmarks, q, inlier_r2);
      if (j < 0) continue;
      ++used;
      const Vec2 e = q - landmarks[static_cast<std::size_t>(j)];
      const double J[2][3] = {{1, 0, -rp.y}, {0, 1, rp.x}};
      const double r[2] = {e.x, e.y};
      for (int u = 0; u < 3; ++u) {
        for (int v = 0; v < 3; ++v) A[u][v] += wm * (J[0][u] * J[0][v] + J[1][u] * J[1][v]);
        b[u] -= wm * (J[0][u] * r[0] + J[1][u] * r[1]);
      }
    }
    if (used == 0) break;
    // A parameter the prior fixes exactly does not move.
    for (int k = 0; k < 3; ++k) {
      const bool fixed = k < 2 ? !free_t : !free_r;
      if (!fixed) continue;
      for (int m = 0; m < 3; ++m) A[k][m] = A[m][k] = 0;
      A[k][k] = 1;
      b[k] = 0;
    }
    double d[3] = {0, 0, 0};
    if (!solve3(A, b, d)) break;
    for (int k = 0; k < 3; ++k) x[k] += d[k];
    x[2] = wrap_angle(x[2]);
  }
  out.pose = {{x[0], x[1]}, x[2]};
  if (!free_t) out.pose.p = predicted.p;
  if (!free_r) out.pose.theta = predicted.theta;
  out.inliers = count_inliers(estimates, landmarks, out.pose, inlier_r2);
  return out;
}

}  // namespace amm
