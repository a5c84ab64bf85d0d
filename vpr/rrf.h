// Reciprocal-rank features: f[c] = 1/rank(c) for the top-T classes of a
// ranking, 0 elsewhere; sparse.
//
// Promise: an Rrf holds at most kMaxRrfRank entries (class, rank from 1), sorted by
// class id. Values are exact rationals: value = 1/rank, and l1_units() is the exact L1
// distance times kRrfUnit (the least common multiple of 1..kMaxRrfRank, so every 1/rank
// is a whole number of units). l1() is that exact value rounded to double; an engine
// that compares L1 with a threshold (the NNQL rho = 2) compares l1_units() with
// rho * kRrfUnit and so never depends on float rounding or summation order. l1 is
// symmetric; classes outside both lists contribute 0, a class in one list only
// contributes its value.
#pragma once

#include <cstdint>
#include <vector>

namespace amm {

class PlaceRecognizer;

inline constexpr int kMaxRrfRank = 40;

namespace detail {
constexpr std::int64_t gcd64(std::int64_t a, std::int64_t b) { return b == 0 ? a : gcd64(b, a % b); }
constexpr std::int64_t lcm_upto(int n) {
  std::int64_t l = 1;
  for (int i = 2; i <= n; ++i) l = l / gcd64(l, i) * i;
  return l;
}
}  // namespace detail

// lcm(1..40) = 5342931457063200 (< 2^53, exact in a double).
inline constexpr std::int64_t kRrfUnit = detail::lcm_upto(kMaxRrfRank);

namespace detail {
// kRrfUnit / rank for ranks 0..kMaxRrfRank (0 unused): a load instead of a 64-bit division
// in the L1 loops of the radius indexes.
struct RrfUnitTable {
  std::int64_t by_rank[kMaxRrfRank + 1] = {};
  constexpr RrfUnitTable() {
    for (int r = 1; r <= kMaxRrfRank; ++r) by_rank[r] = kRrfUnit / r;
  }
};
inline constexpr RrfUnitTable kRrfUnits{};
}  // namespace detail

struct RrfDef {
  int top = 10;           // T: how many ranked classes carry a value (1..kMaxRrfRank)
  void validate() const;  // throws VprError unless top is in 1..kMaxRrfRank
};

struct RrfEntry {
  std::int32_t cls = 0;
  std::int32_t rank = 1;  // 1 = best
  double value() const { return 1.0 / rank; }
  std::int64_t units() const {
    return rank >= 1 && rank <= kMaxRrfRank ? detail::kRrfUnits.by_rank[rank] : kRrfUnit / rank;
  }
  bool operator==(const RrfEntry&) const = default;
};

struct Rrf {
  std::vector<RrfEntry> entries;  // sorted by cls, distinct classes

  std::size_t size() const { return entries.size(); }
  // 1/rank of `cls`, or 0 when it is not among the top classes.
  double value(std::int32_t cls) const;
  bool operator==(const Rrf&) const = default;
};

// top_classes[r] is the class at rank r + 1. Throws VprError on more than kMaxRrfRank
// classes, a negative class id or a repeated class.
Rrf make_rrf(const std::vector<std::int32_t>& top_classes);
// The RRF of a query under a recognizer: make_rrf of its top def.top classes.
Rrf make_rrf(const PlaceRecognizer& recognizer, std::uint64_t query, const RrfDef& def = {});

std::int64_t l1_units(const Rrf& a, const Rrf& b);
double l1(const Rrf& a, const Rrf& b);

}  // namespace amm
