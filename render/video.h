// Episode videos: one frame per step, drawn like the frames of the episode figure.
//
// Promise: a VideoWriter tries the codecs in order (default: H.264 'avc1' in .mp4 and
// VP9 'VP90' in .webm, which browsers play, then Motion-JPEG 'MJPG' in .avi, which OpenCV
// can always write with its built-in encoder) and keeps the first one whose writer opens
// and accepts a first frame; the file gets that codec's extension (so "ep.mp4" may become
// "ep.webm" or "ep.avi") and the result says which codec was used and whether it was a
// fallback. Frames go to a temporary file
// "<stem>.tmp-<pid>.<ext>" beside the final one, renamed into place by finish(); a writer
// destroyed without finish() (an exception, a cancelled run) removes its temporary file,
// so no half-written video ever carries the final name. No codec opening is a
// RenderError listing what was tried. Frames must all have the size given at opening.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "render/canvas.h"
#include "render/episode_figure.h"
#include "render/image.h"

namespace amm {

struct VideoCodec {
  std::string fourcc;     // four characters, e.g. "avc1"
  std::string extension;  // container, e.g. "mp4"
  std::string name{};     // for people, e.g. "H.264" (empty: the fourcc)
};

std::vector<VideoCodec> default_video_codecs();  // avc1/.mp4 (H.264), VP90/.webm (VP9), MJPG/.avi
// The codecs of a container: .mp4 the defaults; .webm VP9, then VP8 ('VP80'), then
// Motion-JPEG; .avi Motion-JPEG alone; empty for any other extension.
std::vector<VideoCodec> video_codecs_for_extension(const std::string& extension);

struct VideoResult {
  std::string path;                 // the file written (its extension is the codec's)
  std::string fourcc;               // the codec used
  std::string codec;                // its name, e.g. "H.264"
  bool fallback = false;            // not the first codec asked for
  std::vector<std::string> failed;  // codecs tried before, "fourcc/.ext"
  int frames = 0, width = 0, height = 0;
  double fps = 0;
};

class VideoWriter {
 public:
  VideoWriter(const std::string& path, int width, int height, double fps,
              const std::vector<VideoCodec>& codecs = default_video_codecs());
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  const std::string& path() const;    // where finish() will put the video
  const std::string& fourcc() const;  // the codec in use
  const std::string& codec() const;   // its name
  void write(const Image& frame);
  // Closes the file and renames it into place; throws if nothing was written.
  VideoResult finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct VideoDef {
  double fps = 4;
  int frame_size = 720;  // px, square (rounded up to a multiple of 8 for the encoders)
  std::vector<VideoCodec> codecs = default_video_codecs();
  // How each frame is drawn; its steps, columns and frame_size are not used.
  EpisodeFigureDef frame;
};

// Frames for steps 0..T of the episode. Without a canvas a default one is created.
VideoResult write_episode_video(const std::string& path, const EpisodeHistory& input, const VideoDef& def = {},
                                Canvas* canvas = nullptr);

// What a video file holds, found by decoding every frame (so the count is exact).
struct VideoInfo {
  int frames = 0, width = 0, height = 0;
  double fps = 0;
};
VideoInfo read_video_info(const std::string& path);

}  // namespace amm
