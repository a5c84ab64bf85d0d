#include "render/image.h"

#include <cassert>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"
#include "render/canvas.h"

namespace amm {

Image::Image(int w, int h, Color fill) : width(w), height(h) {
  if (w < 0 || h < 0) throw RenderError("image size must not be negative");
  bgr.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3);
  for (std::size_t i = 0; i < bgr.size(); i += 3) {
    bgr[i] = fill.b;
    bgr[i + 1] = fill.g;
    bgr[i + 2] = fill.r;
  }
}

Color Image::at(int x, int y) const {
  assert(x >= 0 && y >= 0 && x < width && y < height);
  const std::size_t i =
      (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 3;
  return {bgr[i + 2], bgr[i + 1], bgr[i]};
}

void Image::set(int x, int y, Color c) {
  assert(x >= 0 && y >= 0 && x < width && y < height);
  const std::size_t i =
      (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 3;
  bgr[i] = c.b;
  bgr[i + 1] = c.g;
  bgr[i + 2] = c.r;
}

std::string encode_png(const Image& image) {
  if (image.empty() || image.bgr.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    throw RenderError("cannot encode an empty or malformed image as PNG");
  const cv::Mat m(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.bgr.data()));
  std::vector<std::uint8_t> bytes;
  // Compression 3: nearly the size of the default 6 at a fraction of the time.
  if (!cv::imencode(".png", m, bytes, {cv::IMWRITE_PNG_COMPRESSION, 3}))
    throw RenderError("OpenCV could not encode a PNG");
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

void write_png(const Image& image, const std::string& path) {
  std::string bytes;
  try {
    bytes = encode_png(image);
  } catch (const RenderError& e) {
    throw RenderError("cannot write " + path + ": " + e.what());
  }
  write_file_atomic(path, bytes);
}

Image read_image(const std::string& path) {
  const cv::Mat m = cv::imread(path, cv::IMREAD_COLOR);
  if (m.empty()) throw RenderError("cannot read the image " + path + " (missing, or not a format OpenCV decodes)");
  Image img;
  img.width = m.cols;
  img.height = m.rows;
  img.bgr.resize(static_cast<std::size_t>(m.cols) * m.rows * 3);
  for (int r = 0; r < m.rows; ++r)
    std::copy_n(m.ptr<std::uint8_t>(r), static_cast<std::size_t>(m.cols) * 3,
                img.bgr.data() + static_cast<std::size_t>(r) * m.cols * 3);
  return img;
}

}  // namespace amm
