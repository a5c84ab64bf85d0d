#include "eval/localizer_cli.h"

#include <algorithm>
#include <cmath>
#include <ostream>

#include "core/rng.h"
#include "core/text.h"
#include "eval/map_matcher.h"
#include "eval/ransac_localizer.h"
#include "sim/layout.h"

namespace amm {

namespace {

// Degrees in (-180, 180] after rounding to 6 decimals.
std::string theta_deg(double theta) {
  double deg = rad2deg(wrap_angle(theta));
  deg = std::round(deg * 1e6) / 1e6;
  if (deg <= -180.0) deg += 360.0;
  return format_fixed(deg, 6);
}

}  // namespace

std::string hypotheses_csv(const std::vector<PoseHypothesis>& hyps, int top_k) {
  std::string s = "rank,x,y,theta_deg,score\n";
  const std::size_t n = std::min(hyps.size(), static_cast<std::size_t>(std::max(top_k, 0)));
  for (std::size_t k = 0; k < n; ++k) {
    const PoseHypothesis& h = hyps[k];
    s += std::to_string(k + 1) + "," + format_fixed(h.pose.p.x, 6) + "," + format_fixed(h.pose.p.y, 6) + "," +
         theta_deg(h.pose.theta) + "," + format_fixed(h.score, 6) + "\n";
  }
  return s;
}

std::vector<PoseHypothesis> localize_hypotheses(const PoleMap& map, const PoleMap& local, int top_k,
                                                std::uint64_t seed) {
  if (top_k < 1 || top_k > 1000) {
    throw LocalizeError("--top must be in [1, 1000] (got " + std::to_string(top_k) + ")");
  }
  RansacDef def;
  def.max_hypotheses = std::max(def.max_hypotheses, top_k);
  const RansacLocalizer localizer(map, def);
  Rng rng(seed);
  return localizer.localize(pole_positions(local), rng);
}

int run_localize(const std::string& map_csv, const std::string& local_csv, int top_k, std::ostream& out) {
  if (top_k < 1 || top_k > 1000) {
    throw LocalizeError("--top must be in [1, 1000] (got " + std::to_string(top_k) + ")");
  }
  const PoleMap map = read_pole_csv(map_csv);      // LayoutError naming file:line
  const PoleMap local = read_pole_csv(local_csv);  // an empty file is an error too
  const std::vector<PoseHypothesis> hyps = localize_hypotheses(map, local, top_k);
  out << hypotheses_csv(hyps, top_k);
  out.flush();
  if (!out) throw LocalizeError("could not write the hypotheses");
  return 0;
}

}  // namespace amm
