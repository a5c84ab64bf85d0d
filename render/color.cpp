#include "render/color.h"

namespace amm {

Color palette(int i) {
  static constexpr Color kTab10[10] = {colors::blue,  colors::orange, colors::green,   colors::red,   colors::purple,
                                       colors::brown, colors::pink,   {127, 127, 127}, colors::olive, colors::cyan};
  return kTab10[(i < 0 ? 0 : i) % 10];
}

}  // namespace amm
