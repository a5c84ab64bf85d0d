// render/video.h: episode videos and the codec fallback.
#include "render/video.h"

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

TEST(RenderVideo, EpisodeVideoHasOneFramePerStep) {
  TempDir dir;
  auto canvas = make_canvas({64, 64});
  const EpisodeHistory in = line_episode(6);
  VideoDef def;
  def.frame_size = 160;
  const VideoResult r = write_episode_video((dir.path / "ep.mp4").string(), in, def, canvas.get());
  EXPECT_EQ(r.frames, 6);
  EXPECT_EQ(r.width, 160);
  EXPECT_FALSE(r.fourcc.empty());
  EXPECT_EQ(fs::path(r.path).parent_path(), dir.path);
  const VideoInfo info = read_video_info(r.path);
  EXPECT_EQ(info.frames, 6);
  EXPECT_EQ(info.width, 160);
  EXPECT_EQ(info.height, 160);
  EXPECT_EQ(dir.files(), std::vector<std::string>{fs::path(r.path).filename().string()});
}

// Browsers play H.264 in MP4 and VP9 in WebM: those come first, Motion-JPEG last. On
// Debian 12 (libavcodec59 with libx264 and libvpx) the first opens.
TEST(RenderVideo, BrowserCodecsComeFirstAndOpenHere) {
  const std::vector<VideoCodec> codecs = default_video_codecs();
  ASSERT_EQ(codecs.size(), 3u);
  EXPECT_EQ(codecs[0].fourcc + "/" + codecs[0].extension, "avc1/mp4");
  EXPECT_EQ(codecs[1].fourcc + "/" + codecs[1].extension, "VP90/webm");
  EXPECT_EQ(codecs.back().fourcc + "/" + codecs.back().extension, "MJPG/avi");
  TempDir dir;
  auto canvas = make_canvas({64, 64});
  const EpisodeHistory in = line_episode(5);
  VideoDef def;
  def.frame_size = 128;
  const VideoResult h264 = write_episode_video((dir.path / "ep.mp4").string(), in, def, canvas.get());
  EXPECT_EQ(h264.fourcc, "avc1");
  EXPECT_EQ(h264.codec, "H.264");
  EXPECT_FALSE(h264.fallback);
  EXPECT_NE(read_file(h264.path).find("avcC"), std::string::npos) << "an H.264 (avcC) track";
  EXPECT_EQ(read_video_info(h264.path).frames, 5);
  def.codecs = video_codecs_for_extension(".webm");
  const VideoResult vp9 = write_episode_video((dir.path / "ep.webm").string(), in, def, canvas.get());
  EXPECT_EQ(vp9.codec, "VP9");
  EXPECT_EQ(fs::path(vp9.path).extension(), ".webm");
  EXPECT_EQ(read_video_info(vp9.path).frames, 5);
  EXPECT_TRUE(video_codecs_for_extension(".mov").empty());
}

TEST(RenderVideo, FallsBackToTheNextCodecAndSaysSo) {
  TempDir dir;
  VideoWriter w((dir.path / "v.mp4").string(), 32, 32, 5, {{"ZZZZ", "mp4"}, {"MJPG", "avi"}});
  EXPECT_EQ(w.fourcc(), "MJPG");
  Image frame(32, 32, colors::red);
  for (int i = 0; i < 3; ++i) w.write(frame);
  EXPECT_THROW(w.write(Image(16, 16)), RenderError);
  const VideoResult r = w.finish();
  EXPECT_TRUE(r.fallback);
  EXPECT_EQ(r.failed, std::vector<std::string>{"ZZZZ/.mp4"});
  EXPECT_EQ(fs::path(r.path).extension(), ".avi");
  EXPECT_EQ(read_video_info(r.path).frames, 3);
  EXPECT_EQ(dir.files(), std::vector<std::string>{"v.avi"});
}

TEST(RenderVideo, UnfinishedVideoLeavesNoFile) {
  TempDir dir;
  {
    VideoWriter w((dir.path / "v.mp4").string(), 32, 32, 5, {{"MJPG", "avi"}});
    w.write(Image(32, 32, colors::blue));
  }
  EXPECT_TRUE(dir.files().empty());
  EXPECT_THROW(VideoWriter((dir.path / "v.mp4").string(), 32, 32, 5, {{"ZZZZ", "mp4"}}), RenderError);
  EXPECT_TRUE(dir.files().empty());
}

}  // namespace
}  // namespace amm
