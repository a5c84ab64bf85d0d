// libFuzzer target for the pole/map CSV reader (sim/layout.h parse_pole_csv()), which
// reads file layouts and both files of `amm localize`.
//
// Input: CSV text. The reader must either return poles or throw LayoutError with a
// one-line message located at the text ("fuzz.csv:"); anything else escaping, a crash
// or a sanitizer report is a bug. Returned poles must be within the documented range,
// and printed as `amm poles` prints them (pole,x,y) they must read back to the same
// poles within the printed precision.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/text.h"
#include "sim/layout.h"
#include "tests/fuzz/fuzz_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  amm::PoleMap map;
  try {
    map = amm::parse_pole_csv(text, "fuzz.csv");
  } catch (const amm::LayoutError& e) {
    amm::fuzz::check_error_line("pole_csv", e.what(), {"fuzz.csv:"}, 2000);
    return 0;
  }
  if (map.empty()) amm::fuzz::bug("pole_csv", "no poles and no error", text.substr(0, 200));
  std::string printed = "pole,x,y\n";
  for (std::size_t i = 0; i < map.size(); ++i) {
    const amm::Pole& p = map.poles[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || std::fabs(p.x) > amm::kMaxPoleCoordinate ||
        std::fabs(p.y) > amm::kMaxPoleCoordinate)
      amm::fuzz::bug("pole_csv", "a pole outside the documented range", text.substr(0, 200));
    printed += std::to_string(i) + "," + amm::format_fixed(p.x) + "," + amm::format_fixed(p.y) + "\n";
  }
  // Outside the try: printed poles that do not read back are a bug.
  const amm::PoleMap back = amm::parse_pole_csv(printed, "printed.csv");
  if (back.size() != map.size())
    amm::fuzz::bug("pole_csv", "pole,x,y round trip changed the count", printed.substr(0, 200));
  for (std::size_t i = 0; i < map.size(); ++i) {
    if (std::fabs(back.poles[i].x - map.poles[i].x) > 0.01 || std::fabs(back.poles[i].y - map.poles[i].y) > 0.01)
      amm::fuzz::bug("pole_csv", "pole,x,y round trip moved a pole", printed.substr(0, 200));
  }
  return 0;
}
