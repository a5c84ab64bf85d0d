// A read-back picture and its files.
//
// Promise: an Image is plain bytes, 3 per pixel in B, G, R order (OpenCV's order), rows
// top first, no padding, so it can be compared, hashed or handed to any image library.
// write_png() never leaves a half-written file: it encodes in memory and writes through
// write_file_atomic() (temporary file, then rename). Failures throw amm::RenderError
// (encoding, decoding) or amm::IoError (the file system), naming the file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "render/color.h"

namespace amm {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> bgr;  // width * height * 3 bytes

  Image() = default;
  Image(int w, int h, Color fill = colors::white);
  bool empty() const { return width <= 0 || height <= 0; }
  // The opaque colour of pixel (x, y), (0, 0) being the top-left pixel; no bounds check
  // beyond an assertion.
  Color at(int x, int y) const;
  void set(int x, int y, Color c);
};

// PNG bytes of the image.
std::string encode_png(const Image& image);
// Writes a PNG atomically (see Promise).
void write_png(const Image& image, const std::string& path);
// Reads any picture OpenCV can decode (PNG, JPEG, ...) as a 3-channel image.
Image read_image(const std::string& path);

}  // namespace amm
