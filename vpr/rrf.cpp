#include "vpr/rrf.h"

#include <algorithm>
#include <cstdint>
#include <string>

#include "vpr/error.h"
#include "vpr/place_recognizer.h"

namespace amm {

static_assert(kRrfUnit == 5342931457063200LL, "lcm(1..40)");
// The unit is exact in a double, and the largest l1_units (two disjoint lists of 40:
// 2 * H_40 * unit, about 4.6e16) fits an int64 with a wide margin.
static_assert(kRrfUnit < (std::int64_t{1} << 53));
static_assert(kRrfUnit < INT64_MAX / (2 * 5));

double Rrf::value(std::int32_t cls) const {
  const auto it = std::lower_bound(entries.begin(), entries.end(), cls,
                                   [](const RrfEntry& e, std::int32_t c) { return e.cls < c; });
  return it != entries.end() && it->cls == cls ? it->value() : 0.0;
}

Rrf make_rrf(const std::vector<std::int32_t>& top_classes) {
  if (top_classes.size() > static_cast<std::size_t>(kMaxRrfRank))
    throw VprError("reciprocal-rank feature: " + std::to_string(top_classes.size()) + " classes, at most " +
                   std::to_string(kMaxRrfRank) + " are supported");
  Rrf f;
  f.entries.reserve(top_classes.size());
  for (std::size_t r = 0; r < top_classes.size(); ++r) {
    if (top_classes[r] < 0)
      throw VprError("reciprocal-rank feature: negative class id " + std::to_string(top_classes[r]));
    f.entries.push_back({top_classes[r], static_cast<std::int32_t>(r + 1)});
  }
  std::sort(f.entries.begin(), f.entries.end(), [](const RrfEntry& a, const RrfEntry& b) { return a.cls < b.cls; });
  for (std::size_t i = 1; i < f.entries.size(); ++i)
    if (f.entries[i].cls == f.entries[i - 1].cls)
      throw VprError("reciprocal-rank feature: class " + std::to_string(f.entries[i].cls) + " appears twice");
  return f;
}

void RrfDef::validate() const {
  if (top < 1 || top > kMaxRrfRank)
    throw VprError("reciprocal-rank feature: top must be in 1.." + std::to_string(kMaxRrfRank) + ", got " +
                   std::to_string(top));
}

Rrf make_rrf(const PlaceRecognizer& recognizer, std::uint64_t query, const RrfDef& def) {
  def.validate();
  thread_local std::vector<std::int32_t> top;
  recognizer.top(query, def.top, top);
  return make_rrf(top);
}

std::int64_t l1_units(const Rrf& a, const Rrf& b) {
  std::int64_t sum = 0;
  std::size_t i = 0, j = 0;
  const auto& x = a.entries;
  const auto& y = b.entries;
  while (i < x.size() && j < y.size()) {
    if (x[i].cls < y[j].cls) {
      sum += x[i++].units();
    } else if (y[j].cls < x[i].cls) {
      sum += y[j++].units();
    } else {
      const std::int64_t d = x[i++].units() - y[j++].units();
      sum += d < 0 ? -d : d;
    }
  }
  for (; i < x.size(); ++i) sum += x[i].units();
  for (; j < y.size(); ++j) sum += y[j].units();
  return sum;
}

double l1(const Rrf& a, const Rrf& b) { return static_cast<double>(l1_units(a, b)) / static_cast<double>(kRrfUnit); }

}  // namespace amm
