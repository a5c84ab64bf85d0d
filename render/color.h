// Colours of figures and videos.
//
// Promise: a Color is 8-bit sRGB with straight (not premultiplied) alpha, 255 = opaque,
// laid out r, g, b, a in memory (back-ends may upload it as GL_UNSIGNED_BYTE RGBA).
// palette(i) is a fixed qualitative palette of 10 colours (the widely used "tab10"
// values), cycling for i >= 10, so the i-th method of a figure always gets the same
// colour.
#pragma once

#include <cstdint>

namespace amm {

struct Color {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;
  // The same colour with opacity `alpha` in [0, 1] (clamped).
  constexpr Color with_alpha(double alpha) const {
    const double c = alpha < 0 ? 0 : (alpha > 1 ? 1 : alpha);
    return {r, g, b, static_cast<std::uint8_t>(c * 255.0 + 0.5)};
  }
  bool operator==(const Color&) const = default;
};
static_assert(sizeof(Color) == 4, "Color must be 4 packed bytes (r, g, b, a)");

namespace colors {
inline constexpr Color white{255, 255, 255};
inline constexpr Color black{0, 0, 0};
inline constexpr Color grey{128, 128, 128};
inline constexpr Color light_grey{225, 225, 225};
inline constexpr Color dark_grey{70, 70, 70};
inline constexpr Color blue{31, 119, 180};
inline constexpr Color orange{255, 127, 14};
inline constexpr Color green{44, 160, 44};
inline constexpr Color red{214, 39, 40};
inline constexpr Color purple{148, 103, 189};
inline constexpr Color brown{140, 86, 75};
inline constexpr Color pink{227, 119, 194};
inline constexpr Color olive{188, 189, 34};
inline constexpr Color cyan{23, 190, 207};
}  // namespace colors

// The i-th colour of the qualitative palette (blue, orange, green, red, purple, brown,
// pink, grey, olive, cyan), cycling; negative i counts as 0.
Color palette(int i);

}  // namespace amm
