#include "app/localizer_cli.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <ostream>
#include <unordered_map>

#include "core/rng.h"
#include "core/text.h"
#include "matching/map_matcher.h"
#include "matching/ransac_localizer.h"
#include "sim/layout.h"

namespace amm {

namespace {

// Pairs of points closer than `reach`, counted through a hash grid of `reach` cells;
// the count stops just past `limit` (so the work is bounded by the budget, not by n^2).
std::size_t count_pairs(const std::vector<Vec2>& pts, double reach, std::size_t limit) {
  std::unordered_map<std::uint64_t, std::vector<int>> cells;
  const auto cell = [&](Vec2 p) {
    return std::pair<std::int64_t, std::int64_t>(static_cast<std::int64_t>(std::floor(p.x / reach)),
                                                 static_cast<std::int64_t>(std::floor(p.y / reach)));
  };
  const auto key = [](std::int64_t cx, std::int64_t cy) {
    return (static_cast<std::uint64_t>(cx) << 32) ^ (static_cast<std::uint64_t>(cy) & 0xffffffffULL);
  };
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto [cx, cy] = cell(pts[i]);
    cells[key(cx, cy)].push_back(static_cast<int>(i));
  }
  std::size_t n = 0;
  const double r2 = reach * reach;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto [cx, cy] = cell(pts[i]);
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = cells.find(key(cx + dx, cy + dy));
        if (it == cells.end()) continue;
        for (const int j : it->second) {
          if (static_cast<std::size_t>(j) > i && (pts[static_cast<std::size_t>(j)] - pts[i]).norm2() <= r2 &&
              ++n > limit)
            return n;
        }
      }
    }
  }
  return n;
}

void check_pairs(const std::vector<Vec2>& pts, double reach, std::size_t limit, const std::string& file,
                 const char* what) {
  if (count_pairs(pts, reach, limit) > limit) {
    throw LocalizeError(one_line(file, 400) + ": the " + what + " has more than " + std::to_string(limit) +
                        " landmark pairs within " + format_fixed(reach, 2) +
                        " m of each other, the budget of amm localize (docs/RELIABILITY.md); use a sparser file");
  }
}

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

std::vector<PoseHypothesis> localize_hypotheses(const PoleMap& map, const PoleMap& local, int top_k, std::uint64_t seed,
                                                const std::string& map_name, const std::string& local_name) {
  if (top_k < 1 || top_k > 1000) {
    throw LocalizeError("--top must be in [1, 1000] (got " + std::to_string(top_k) + ")");
  }
  RansacDef def;
  def.max_hypotheses = std::max(def.max_hypotheses, top_k);
  // The pair tables drive memory and time: refused before they are built.
  const std::vector<Vec2> local_points = pole_positions(local);
  check_pairs(pole_positions(map), def.max_pair_length + def.pair_tolerance, def.max_pairs, map_name, "map");
  check_pairs(local_points, def.max_pair_length, kMaxLocalizeLocalPairs, local_name, "local map");
  const RansacLocalizer localizer(map, def);
  Rng rng(seed);
  return localizer.localize(local_points, rng);
}

int run_localize(const std::string& map_csv, const std::string& local_csv, int top_k, std::ostream& out) {
  if (top_k < 1 || top_k > 1000) {
    throw LocalizeError("--top must be in [1, 1000] (got " + std::to_string(top_k) + ")");
  }
  const PoleMap map = read_pole_csv(map_csv);      // LayoutError naming file:line
  const PoleMap local = read_pole_csv(local_csv);  // an empty file is an error too
  const std::vector<PoseHypothesis> hyps = localize_hypotheses(map, local, top_k, kLocalizeCliSeed, map_csv, local_csv);
  out << hypotheses_csv(hyps, top_k);
  out.flush();
  if (!out) throw LocalizeError("could not write the hypotheses");
  return 0;
}

}  // namespace amm
