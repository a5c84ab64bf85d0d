// ics_shift_table [MAPS] [SEED]: the ICS axis error (degrees) of ics.axis_rule entropy and
// robust on local maps of straight edges and rectangle corners at shift fractions 0, 10,
// 30 and 50 %: the error against the edge and the change the shift makes
// (tests/perception/ics_shift.h defines the maps), as a Markdown table.
#include <cstdio>
#include <cstdlib>

#include "tests/perception/ics_shift.h"

using namespace amm;
using namespace amm::test;

int main(int argc, char** argv) {
  const int maps = argc > 1 ? std::atoi(argv[1]) : 1000;
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
  if (maps < 1) {
    std::fprintf(stderr, "usage: ics_shift_table [MAPS >= 1] [SEED]\n");
    return 2;
  }
  std::printf(
      "| scene | shift | error: entropy median / p95 / <= 1 deg | error: robust median / p95 / <= 1 deg | change: "
      "entropy median / p95 / > 45 deg | change: robust median / p95 / > 45 deg |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (EdgeScene scene : {EdgeScene::Edge, EdgeScene::Corner}) {
    for (double f : {0.0, 0.1, 0.3, 0.5}) {
      IcsDef e, r;
      r.axis_rule = IcsAxisRule::Robust;
      const AxisErrorStats a = shifted_axis_errors(scene, f, e, seed, maps);
      const AxisErrorStats b = shifted_axis_errors(scene, f, r, seed, maps);
      const AxisErrorStats ca = shifted_axis_errors(scene, f, e, seed, maps, true);
      const AxisErrorStats cb = shifted_axis_errors(scene, f, r, seed, maps, true);
      std::printf(
          "| %s | %.0f %% | %.2f / %.2f / %.1f %% | %.2f / %.2f / %.1f %% | %.2f / %.2f / %.1f %% | %.2f / %.2f / %.1f "
          "%% |\n",
          edge_scene_name(scene), 100 * f, a.median, a.p95, 100 * a.within_1deg, b.median, b.p95, 100 * b.within_1deg,
          ca.median, ca.p95, 100 * ca.above_45deg, cb.median, cb.p95, 100 * cb.above_45deg);
    }
  }
  return 0;
}
