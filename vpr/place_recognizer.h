// The VPR model as a ranking function.
//
// Promise: a PlaceRecognizer maps a 64-bit descriptor code to an ordering of its classes
// 0..num_classes()-1, best first. rank() returns all classes; top(q, t) returns exactly
// the first min(t, num_classes()) entries of rank(q) (none for t <= 0). Equal scores are
// always ordered by class index, so rankings are deterministic. Both are const and safe to
// call from several threads at once. Other VPR models (a Bayes filter, an image retrieval
// engine, a learned model) plug in by implementing rank(); overriding top() is optional
// and only for speed.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace amm {

class PlaceRecognizer {
 public:
  virtual ~PlaceRecognizer() = default;

  virtual int num_classes() const = 0;

  // All classes, best first, ties by class index. `ranking` is overwritten.
  virtual void rank(std::uint64_t query, std::vector<std::int32_t>& ranking) const = 0;

  // The first t entries of rank(query). `out` is overwritten.
  virtual void top(std::uint64_t query, int t, std::vector<std::int32_t>& out) const {
    rank(query, out);
    const std::size_t keep = static_cast<std::size_t>(std::clamp(t, 0, num_classes()));
    if (out.size() > keep) out.resize(keep);
  }
};

}  // namespace amm
