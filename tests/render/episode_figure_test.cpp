// render/episode_figure.h: the episode figure (Fig. 3 style).
#include "render/episode_figure.h"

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

TEST(RenderEpisodeFigure, HasTheRequestedSizeAndSkipsStepsBeyondTheEpisode) {
  auto canvas = make_canvas({64, 64});
  EpisodeHistory in = line_episode(10);  // steps 0..9
  EpisodeFigureDef def;
  def.frame_size = 200;
  def.legend = false;
  EXPECT_EQ(episode_figure_steps(in, def), (std::vector<int>{1, 4, 6, 9}));
  Image img = render_episode_figure(in, def, canvas.get());
  EXPECT_EQ(img.width, 600);   // 3 columns
  EXPECT_EQ(img.height, 400);  // 2 rows
  def.steps = {2};
  img = render_episode_figure(in, def, canvas.get());
  EXPECT_EQ(img.width, 200);
  EXPECT_EQ(img.height, 200);
  // The legend and the caption go below the grid.
  def.legend = true;
  def.caption = "a caption";
  img = render_episode_figure(in, def, canvas.get());
  EXPECT_EQ(img.width, 200);
  EXPECT_GT(img.height, 240);
  EXPECT_EQ(img.height, static_cast<int>(episode_figure_size(in, def).y));
  def.steps = {10, 40};
  EXPECT_THROW(render_episode_figure(in, def, canvas.get()), RenderError);
  in.detected[3].push_back(99);
  def.steps = {1};
  EXPECT_THROW(render_episode_figure(in, def, canvas.get()), RenderError);
}

TEST(RenderEpisodeFigure, DetectedPolesRobotAndHypothesesAreWhereTheyShouldBe) {
  auto canvas = make_canvas({64, 64});
  EpisodeHistory in;
  in.poles = {{490, 500}, {510, 500}, {500, 520}};
  in.poses = {{{500, 490}, 0}, {{500, 495}, M_PI / 2}};
  in.detected = {{0}, {}};  // pole 0 at step 0; poles 1, 2 never
  in.hypotheses = {{}, {{{{480, 480}, 0}, 0.9}, {{{520, 480}, 0}, 0.3}}};
  EpisodeFigureDef def;
  def.steps = {1};
  def.frame_size = 400;
  def.view = EpisodeView::fixed;
  def.fixed_view = {{460, 460}, {540, 540}};
  def.show_counts = false;
  const Image img = render_episode_figure(in, def, canvas.get());
  const ViewTransform v = episode_frame_view({0, 0, 400, 400}, in, 1, def);
  // The ring around the detected pole (radius ~4.6 px) is in the detected colour; the
  // pole itself is a grey dot; undetected poles have no ring.
  EXPECT_GT(count_near(img, around(v.to_px(in.poles[0]), 6), def.detected_color, 40), 8);
  EXPECT_TRUE(near(img.at(int(v.to_px(in.poles[0]).x), int(v.to_px(in.poles[0]).y)), def.pole_color, 40));
  EXPECT_EQ(count_near(img, around(v.to_px(in.poles[1]), 6), def.detected_color, 40), 0);
  EXPECT_EQ(count_near(img, around(v.to_px(in.poles[2]), 6), def.detected_color, 40), 0);
  // The robot at step 1.
  const PixelPoint r = v.to_px(in.poses[1].p);
  EXPECT_TRUE(near(img.at(int(r.x), int(r.y)), def.robot_color, 20));
  // The hypothesis above 50% is drawn in the top score bin's colour, the one below is not.
  for (const Color c : def.hypothesis_colors) {
    EXPECT_EQ(count_near(img, around(v.to_px({520, 480}), 12), c, 40), 0);
  }
  EXPECT_GT(count_near(img, around(v.to_px({480, 480}), 10), def.hypothesis_colors[2], 40), 5);
  // Axes: the frame of the plot is black at its left edge.
  const PixelPoint corner = v.to_px({460, 500});
  EXPECT_GT(count_near(img, {int(corner.x) - 2, int(corner.y) - 2, 3, 5}, colors::black, 30), 0);
}

TEST(RenderEpisodeFigure, HypothesisAtTheRobotLeavesItsHeadingVisible) {
  auto canvas = make_canvas({64, 64});
  EpisodeHistory in;
  in.poles = {{490, 500}};
  in.poses = {{{500, 500}, 0}, {{500, 500}, 0}};
  in.hypotheses = {{}, {{{{500, 500}, 0}, 0.95}}};  // exactly the robot's pose
  EpisodeFigureDef def;
  def.steps = {1};
  def.view = EpisodeView::fixed;
  def.fixed_view = {{460, 460}, {540, 540}};
  def.show_counts = false;
  def.show_trajectory = false;
  const Image img = render_episode_figure(in, def, canvas.get());
  const ViewTransform v = episode_frame_view({0, 0, 400, 400}, in, 1, def);
  const PixelPoint r = v.to_px({500, 500});
  // The heading line (to the right, 17 px): robot colour all along, over the hypothesis.
  for (int dx = 7; dx <= 15; dx += 2) EXPECT_TRUE(near(img.at(int(r.x) + dx, int(r.y)), def.robot_color, 40)) << dx;
  // The hypothesis ring shows around the robot's disc.
  EXPECT_GT(count_near(img, around(r, 10), def.hypothesis_colors[2], 40), 10);
}

TEST(RenderEpisodeFigure, DriftDrawsTheEstimatedTrajectoryToo) {
  auto canvas = make_canvas({64, 64});
  EpisodeHistory in = line_episode(6);
  EpisodeFigureDef def;
  def.steps = {5};
  def.view = EpisodeView::fixed;
  def.fixed_view = {{470, 470}, {530, 530}};
  def.show_counts = false;
  in.estimated = in.poses;  // no drift: not drawn, not in the legend
  const ViewTransform v = episode_frame_view({0, 0, 400, 400}, in, 5, def);
  const PixelPoint mid = v.to_px({489, 490});
  Image img = render_episode_figure(in, def, canvas.get());
  EXPECT_EQ(count_near(img, {0, 0, 400, 400}, def.estimate_color, 40), 0);
  const int no_drift_height = img.height;
  for (std::size_t t = 0; t < in.estimated.size(); ++t) in.estimated[t].p.y -= 7.0;  // 7 m off
  img = render_episode_figure(in, def, canvas.get());
  EXPECT_GT(count_near(img, around(mid, 12), def.estimate_color, 40), 3);
  EXPECT_GE(img.height, no_drift_height);
  // Dummy-map poles: drawn where the environment has no pole, not on one.
  in.dummy_poles = {{500, 520}, in.poles[5]};
  img = render_episode_figure(in, def, canvas.get());
  EXPECT_GT(count_near(img, around(v.to_px({500, 520}), 4), def.dummy_color, 40), 3);
  EXPECT_EQ(count_near(img, around(v.to_px(in.poles[5]), 4), def.dummy_color, 40), 0);
}

TEST(RenderEpisodeFigure, RaysShadeTheSweptArea) {
  auto canvas = make_canvas({64, 64});
  EpisodeHistory in = line_episode(3);
  EpisodeFigureDef def;
  def.steps = {2};
  def.frame_size = 300;
  def.show_trajectory = false;
  def.detected_color = colors::black;
  const ViewTransform v = episode_frame_view({0, 0, 300, 300}, in, 2, def);
  const Vec2 probe = in.poses[2].p + Vec2{0, -2.0};  // inside the 3 m fan, away from poles
  Image img = render_episode_figure(in, def, canvas.get());
  const Color without = img.at(int(v.to_px(probe).x), int(v.to_px(probe).y));
  def.show_rays = true;
  img = render_episode_figure(in, def, canvas.get());
  const Color with = img.at(int(v.to_px(probe).x), int(v.to_px(probe).y));
  EXPECT_TRUE(near(without, colors::white, 2));
  EXPECT_FALSE(near(with, colors::white, 10));
  EXPECT_GT(with.r, with.b);  // orange tint
}

}  // namespace
}  // namespace amm
