// render/axes.h: ticks.
#include "render/axes.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "core/atomic_file.h"
#include "tests/support/render_support.h"

namespace amm {
namespace {

using namespace amm::test;

TEST(RenderAxes, NiceTicks) {
  EXPECT_EQ(nice_ticks(460, 540, 6), (std::vector<double>{460, 480, 500, 520, 540}));
  EXPECT_EQ(nice_ticks(400, 600, 6), (std::vector<double>{400, 450, 500, 550, 600}));
  EXPECT_EQ(nice_ticks(0, 100, 11).size(), 11u);
  EXPECT_EQ(nice_ticks(0, 100, 11)[3], 30);
  EXPECT_EQ(format_tick(460, 20), "460");
  EXPECT_EQ(format_tick(2.5, 0.5), "2.5");
  EXPECT_EQ(format_tick(-0.0, 1), "0");
  EXPECT_EQ(nice_ceil(83), 90);
  EXPECT_EQ(nice_ceil(100), 100);
  EXPECT_EQ(nice_ceil(0), 0);
  EXPECT_TRUE(nice_ticks(5, 5, 6).empty());
}

}  // namespace
}  // namespace amm
