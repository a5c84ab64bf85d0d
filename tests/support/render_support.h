// Shared helpers of the render tests: no display, colour and pixel checks, a temporary
// folder per test, a small episode.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "render/canvas.h"
#include "render/episode_figure.h"
#include "render/image.h"

namespace amm::test {

namespace fs = std::filesystem;

// Every test runs without a display, as on CI.
class NoDisplay : public ::testing::Environment {
 public:
  void SetUp() override { ::unsetenv("DISPLAY"); }
};
inline const auto* const kNoDisplay = ::testing::AddGlobalTestEnvironment(new NoDisplay);

inline bool near(Color a, Color b, int tol = 6) {
  return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}

// A fresh empty directory, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path = fs::temp_directory_path() /
           ("amm_render_test_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::vector<std::string> files() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(path)) out.push_back(e.path().filename().string());
    return out;
  }
};

// Pixels of `img` inside `r` within `tol` of colour `c`.
inline int count_near(const Image& img, const PixelRect& r, Color c, int tol = 6) {
  int n = 0;
  for (int y = std::max(r.y, 0); y < std::min(r.bottom(), img.height); ++y)
    for (int x = std::max(r.x, 0); x < std::min(r.right(), img.width); ++x) n += near(img.at(x, y), c, tol) ? 1 : 0;
  return n;
}

// The share of pixels whose channels all lie within `tol` of the other picture's (0 when
// the sizes differ).
inline double agreement(const Image& a, const Image& b, int tol) {
  if (a.width != b.width || a.height != b.height) return 0;
  long same = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) same += near(a.at(x, y), b.at(x, y), tol) ? 1 : 0;
  return static_cast<double>(same) / (static_cast<double>(a.width) * a.height);
}

inline PixelRect around(PixelPoint p, int half) {
  return {static_cast<int>(std::floor(p.x)) - half, static_cast<int>(std::floor(p.y)) - half, 2 * half + 1,
          2 * half + 1};
}

// A small episode: poles on a line, the robot moving along it.
inline EpisodeHistory line_episode(int steps) {
  EpisodeHistory in;
  for (int i = 0; i < 30; ++i) in.poles.push_back({480.0 + 2 * i, 500});
  for (int t = 0; t < steps; ++t) {
    in.poses.push_back({{485.0 + 2 * t, 497}, 0.0});
    in.detected.push_back({t, t + 1});
    std::vector<Vec2> rays;
    for (int k = 0; k < 36; ++k)
      rays.push_back(in.poses.back().p + Vec2{std::cos(k * M_PI / 18), std::sin(k * M_PI / 18)} * 3.0);
    in.rays.push_back(rays);
    in.hypotheses.push_back({});
  }
  return in;
}

}  // namespace amm::test
