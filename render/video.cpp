#include "render/video.h"

#include <unistd.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <system_error>

#include "core/atomic_file.h"
#include "core/cancel.h"

namespace amm {

namespace fs = std::filesystem;

std::vector<VideoCodec> default_video_codecs() {
  return {{"avc1", "mp4", "H.264"}, {"VP90", "webm", "VP9"}, {"MJPG", "avi", "Motion-JPEG"}};
}

std::vector<VideoCodec> video_codecs_for_extension(const std::string& extension) {
  std::string e = extension;
  if (!e.empty() && e[0] == '.') e.erase(0, 1);
  if (e == "mp4") return default_video_codecs();
  if (e == "webm") return {{"VP90", "webm", "VP9"}, {"VP80", "webm", "VP8"}, {"MJPG", "avi", "Motion-JPEG"}};
  if (e == "avi") return {{"MJPG", "avi", "Motion-JPEG"}};
  return {};
}

struct VideoWriter::Impl {
  cv::VideoWriter writer;
  std::string tmp, final_path, fourcc, codec;
  std::unique_ptr<TempFileGuard> guard;  // a second Ctrl-C removes the temporary file
  bool fallback = false;
  std::vector<std::string> failed;
  int w = 0, h = 0, frames = 0;
  double fps = 0;
  bool done = false;

  void discard() noexcept {
    try {
      writer.release();
    } catch (...) {
    }
    std::error_code ec;
    if (!tmp.empty()) fs::remove(tmp, ec);
  }
};

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps,
                         const std::vector<VideoCodec>& codecs)
    : impl_(std::make_unique<Impl>()) {
  if (width <= 0 || height <= 0) throw RenderError("video " + path + ": bad frame size");
  if (!(fps > 0)) throw RenderError("video " + path + ": frames per second must be positive");
  if (codecs.empty()) throw RenderError("video " + path + ": no codec to try");
  Impl& m = *impl_;
  m.w = width;
  m.h = height;
  m.fps = fps;
  const fs::path base(path);
  for (std::size_t i = 0; i < codecs.size(); ++i) {
    const VideoCodec& c = codecs[i];
    if (c.fourcc.size() != 4) throw RenderError("video " + path + ": codec '" + c.fourcc + "' is not four characters");
    fs::path final_path = base;
    final_path.replace_extension(c.extension);
    // Only a regular file or a new path is replaced (a symlink: its target); a device
    // or FIFO is refused, since the encoder writes a temporary file that is renamed.
    std::string target;
    check_output_path(final_path.string(), false, &target);  // IoError: bad input (exit 2)
    final_path = target;
    const fs::path tmp = temp_path_for(final_path.string(), c.extension);
    m.guard = std::make_unique<TempFileGuard>(tmp.string());
    const int cc = cv::VideoWriter::fourcc(c.fourcc[0], c.fourcc[1], c.fourcc[2], c.fourcc[3]);
    // The default back-end (FFmpeg when OpenCV has it); for Motion-JPEG also OpenCV's own
    // encoder, which needs no external library.
    std::vector<int> apis = {cv::CAP_ANY};
    if (c.fourcc == "MJPG") apis.push_back(cv::CAP_OPENCV_MJPEG);
    for (int api : apis) {
      try {
        m.writer.open(tmp.string(), api, cc, fps, cv::Size(width, height), true);
      } catch (const cv::Exception&) {
        m.writer.release();
      }
      if (m.writer.isOpened()) break;
      std::error_code ec;
      fs::remove(tmp, ec);
    }
    if (m.writer.isOpened()) {
      m.tmp = tmp.string();
      m.final_path = final_path.string();
      m.fourcc = c.fourcc;
      m.codec = c.name.empty() ? c.fourcc : c.name;
      m.fallback = i > 0;
      return;
    }
    m.guard.reset();
    m.failed.push_back(c.fourcc + "/." + c.extension);
  }
  std::string tried;
  for (const std::string& f : m.failed) tried += (tried.empty() ? "" : ", ") + f;
  throw RenderError("video " + path + ": no encoder would open (tried " + tried +
                    "); is the directory writable and OpenCV built with video I/O?");
}

VideoWriter::~VideoWriter() {
  if (impl_ && !impl_->done) impl_->discard();
}

const std::string& VideoWriter::path() const { return impl_->final_path; }
const std::string& VideoWriter::fourcc() const { return impl_->fourcc; }
const std::string& VideoWriter::codec() const { return impl_->codec; }

void VideoWriter::write(const Image& frame) {
  Impl& m = *impl_;
  if (m.done) throw RenderError("video " + m.final_path + ": write after finish");
  if (frame.width != m.w || frame.height != m.h || frame.bgr.size() != static_cast<std::size_t>(m.w) * m.h * 3)
    throw RenderError("video " + m.final_path + ": frame of " + std::to_string(frame.width) + "x" +
                      std::to_string(frame.height) + " in a " + std::to_string(m.w) + "x" + std::to_string(m.h) +
                      " video");
  const cv::Mat mat(m.h, m.w, CV_8UC3, const_cast<std::uint8_t*>(frame.bgr.data()));
  m.writer.write(mat);
  ++m.frames;
}

VideoResult VideoWriter::finish() {
  Impl& m = *impl_;
  if (m.done) throw RenderError("video " + m.final_path + ": finished twice");
  m.done = true;
  m.writer.release();
  std::error_code ec;
  const auto size = fs::file_size(m.tmp, ec);
  if (m.frames == 0 || ec || size == 0) {
    fs::remove(m.tmp, ec);
    throw RenderError("video " + m.final_path +
                      (m.frames == 0 ? ": no frame was written" : ": the encoder wrote nothing"));
  }
  try {
    keep_target_attributes(m.tmp, m.final_path);  // an existing file keeps its mode and owner
  } catch (const IoError&) {
    fs::remove(m.tmp, ec);
    throw;
  }
  fs::rename(m.tmp, m.final_path, ec);
  if (ec) {
    const std::string why = ec.message();
    fs::remove(m.tmp, ec);
    throw IoError("cannot rename " + m.tmp + " to " + m.final_path + ": " + why);
  }
  VideoResult r;
  r.path = m.final_path;
  r.fourcc = m.fourcc;
  r.codec = m.codec;
  r.fallback = m.fallback;
  r.failed = m.failed;
  r.frames = m.frames;
  r.width = m.w;
  r.height = m.h;
  r.fps = m.fps;
  return r;
}

VideoResult write_episode_video(const std::string& path, const EpisodeHistory& input, const VideoDef& def,
                                Canvas* canvas) {
  if (input.poses.empty()) throw RenderError("video " + path + ": the episode has no poses");
  const int size = (std::max(def.frame_size, 64) + 7) / 8 * 8;
  EpisodeFigureDef fd = def.frame;
  fd.frame_size = size;
  std::unique_ptr<Canvas> own;
  if (!canvas) {
    CanvasDef cd;
    cd.width = cd.height = size;
    own = make_canvas(cd);
    canvas = own.get();
  }
  VideoWriter writer(path, size, size, def.fps, def.codecs);
  for (int t = 0; t < static_cast<int>(input.poses.size()); ++t) {
    throw_if_cancelled();  // the writer's destructor removes the temporary file
    writer.write(render_episode_frame(*canvas, input, t, fd));
  }
  return writer.finish();
}

VideoInfo read_video_info(const std::string& path) {
  cv::VideoCapture cap(path);
  if (!cap.isOpened()) throw RenderError("cannot open the video " + path);
  VideoInfo info;
  info.fps = cap.get(cv::CAP_PROP_FPS);
  cv::Mat frame;
  while (cap.read(frame)) {
    if (frame.empty()) break;
    if (info.frames == 0) {
      info.width = frame.cols;
      info.height = frame.rows;
    }
    ++info.frames;
  }
  return info;
}

}  // namespace amm
