// app/localizer_cli.h: `amm localize`, its CSV and its errors.
#include "app/localizer_cli.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
#include "core/rng.h"
#include "core/text.h"
#include "matching/ransac_localizer.h"
#include "sim/layout.h"
#include "tests/support/matching_cases.h"

using namespace amm;
using namespace amm::test;

TEST(LocalizeCli, WritesRankedCsv) {
  Rng rng(31);
  const std::vector<Vec2> map = random_points(rng, 200, {{0, 0}, {80, 80}});
  const Pose2 truth{{40, 41}, deg2rad(-120)};
  const LocalCase c = make_local(map, truth, 10.0, 0.2, 0.01, rng);
  std::string map_csv = "x,y\n", local_csv = "# local landmarks\n";
  for (const Vec2& p : map) map_csv += format_fixed(p.x, 6) + "," + format_fixed(p.y, 6) + "\n";
  for (const Vec2& p : c.local) local_csv += format_fixed(p.x, 6) + "," + format_fixed(p.y, 6) + "\n";
  const std::string mp = write_temp("loc_map.csv", map_csv), lp = write_temp("loc_local.csv", local_csv);
  std::ostringstream out, again;
  EXPECT_EQ(run_localize(mp, lp, 3, out), 0);
  EXPECT_EQ(run_localize(mp, lp, 3, again), 0);
  EXPECT_EQ(out.str(), again.str());  // fixed seed
  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "rank,x,y,theta_deg,score");
  int rank = 0;
  double prev = 2;
  while (std::getline(in, line)) {
    ++rank;
    const auto f = split(line, ',');
    ASSERT_EQ(f.size(), 5u) << line;
    EXPECT_EQ(*parse_int(f[0]), rank);
    for (std::size_t k = 1; k < 5; ++k) EXPECT_EQ(f[k].size() - f[k].find('.'), 7u) << line;  // 6 decimals
    const double th = *parse_double(f[3]), score = *parse_double(f[4]);
    EXPECT_GT(th, -180.0);
    EXPECT_LE(th, 180.0);
    EXPECT_LE(score, prev);
    prev = score;
    if (rank == 1) {
      EXPECT_NEAR(*parse_double(f[1]), 40, 0.1);
      EXPECT_NEAR(*parse_double(f[2]), 41, 0.1);
      EXPECT_NEAR(th, -120, 1.0);
    }
  }
  EXPECT_GE(rank, 1);
  EXPECT_LE(rank, 3);

  // One local landmark: nothing to localize, the header alone.
  std::ostringstream one;
  EXPECT_EQ(run_localize(mp, write_temp("loc_one.csv", "5,5\n"), 5, one), 0);
  EXPECT_EQ(one.str(), "rank,x,y,theta_deg,score\n");
}

TEST(LocalizeCli, BadInputGivesClearErrors) {
  const std::string good = write_temp("loc_good.csv", "0,0\n3,0\n0,4\n");
  auto message = [](auto&& f) -> std::string {
    try {
      f();
    } catch (const IoError& e) {
      return std::string("IoError: ") + e.what();
    } catch (const LayoutError& e) {
      return std::string("LayoutError: ") + e.what();
    } catch (const LocalizeError& e) {
      return std::string("LocalizeError: ") + e.what();
    }
    return "no error";
  };
  std::ostringstream out;
  const std::string missing = (std::filesystem::path(::testing::TempDir()) / "no_such_map.csv").string();
  std::string m = message([&] { run_localize(missing, good, 5, out); });
  EXPECT_NE(m.find("IoError"), std::string::npos) << m;  // read_file()'s own error, unchanged
  EXPECT_NE(m.find("no_such_map.csv"), std::string::npos) << m;

  const std::string empty = write_temp("loc_empty.csv", "x,y\n");
  m = message([&] { run_localize(good, empty, 5, out); });
  EXPECT_NE(m.find("loc_empty.csv: no poles"), std::string::npos) << m;

  const std::string malformed = write_temp("loc_bad.csv", "x,y\n1,2\n3,abc\n");
  m = message([&] { run_localize(malformed, good, 5, out); });
  EXPECT_NE(m.find("loc_bad.csv:3:"), std::string::npos) << m;

  m = message([&] { run_localize(good, good, 0, out); });
  EXPECT_NE(m.find("LocalizeError: --top"), std::string::npos) << m;
  EXPECT_TRUE(out.str().empty());  // nothing written on error
}

TEST(LocalizeCli, ThetaStaysInHalfOpenRange) {
  PoseHypothesis h;
  h.pose = {{1, 2}, -M_PI + 1e-12};  // rounds to -180.000000: printed as 180
  h.score = 0.5;
  EXPECT_EQ(hypotheses_csv({h}, 1), "rank,x,y,theta_deg,score\n1,1.000000,2.000000,180.000000,0.500000\n");
  h.pose.theta = -1e-12;
  EXPECT_EQ(hypotheses_csv({h, h}, 1), "rank,x,y,theta_deg,score\n1,1.000000,2.000000,0.000000,0.500000\n");
}
