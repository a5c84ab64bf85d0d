#include "vpr/kmeans_recognizer.h"

#include <algorithm>
#include <array>
#include <bit>
#include <utility>

namespace amm {

namespace {

constexpr int kLevels = 65;  // Hamming distances 0..64

// Float distances of one query to all K classes: out[c] = base[c] + sum of w[i][c] over
// the set bits i of q, ascending. Classes are processed in blocks that stay in L1; the
// order of additions for each class is the same in every clone, so the AVX2 and the
// baseline clone give identical bits (only additions: nothing to contract into FMA).
// Not under ThreadSanitizer: the clones' ifunc resolver runs, instrumented, before the
// sanitizer's runtime is up, and crashes the program at load (AMM_TSAN, .ci/run).
#if (defined(__x86_64__) || defined(__i386__)) && !defined(__clang__) && !defined(__SANITIZE_THREAD__)
__attribute__((target_clones("avx2", "default")))
#endif
void float_distances(std::uint64_t q, const float* w, const float* base, std::size_t k, float* out) {
  constexpr std::size_t kBlock = 2048;
  for (std::size_t c0 = 0; c0 < k; c0 += kBlock) {
    const std::size_t c1 = std::min(k, c0 + kBlock);
    float* o = out + c0;
    const std::size_t len = c1 - c0;
    for (std::size_t c = 0; c < len; ++c) o[c] = base[c0 + c];
    for (std::uint64_t v = q; v; v &= v - 1) {
      const float* row = w + static_cast<std::size_t>(std::countr_zero(v)) * k + c0;
      for (std::size_t c = 0; c < len; ++c) o[c] += row[c];
    }
  }
}

// Histogram of distances with four interleaved counters (avoids a store-to-load chain
// when many neighbouring classes share a distance).
std::array<std::uint32_t, kLevels> histogram(const std::uint8_t* d, std::size_t k) {
  std::uint32_t h[4][kLevels] = {};
  std::size_t c = 0;
  for (; c + 4 <= k; c += 4) {
    ++h[0][d[c]];
    ++h[1][d[c + 1]];
    ++h[2][d[c + 2]];
    ++h[3][d[c + 3]];
  }
  for (; c < k; ++c) ++h[0][d[c]];
  std::array<std::uint32_t, kLevels> out{};
  for (int l = 0; l < kLevels; ++l) out[static_cast<std::size_t>(l)] = h[0][l] + h[1][l] + h[2][l] + h[3][l];
  return out;
}

bool less(const std::pair<float, std::int32_t>& a, const std::pair<float, std::int32_t>& b) {
  return a.first < b.first || (a.first == b.first && a.second < b.second);
}

}  // namespace

KMeansPlaceRecognizer::KMeansPlaceRecognizer(PlaceClasses classes, PopcountPath path)
    : classes_(std::move(classes)), path_(path) {
  validate_place_classes(classes_);
  k_ = classes_.size();
  if (!binary()) {
    const std::size_t k = static_cast<std::size_t>(k_);
    constexpr std::size_t d = PlaceClasses::kDims;
    w_.resize(d * k);
    base_.resize(k);
    for (std::size_t c = 0; c < k; ++c) {
      double b = 0;
      for (std::size_t i = 0; i < d; ++i) {
        const float x = classes_.centres[c * d + i];
        w_[i * k + c] = 1.0f - 2.0f * x;
        b += static_cast<double>(x) * static_cast<double>(x);
      }
      base_[c] = static_cast<float>(b);
    }
  }
}

void KMeansPlaceRecognizer::hamming_all(std::uint64_t query, std::vector<std::uint8_t>& d) const {
  d.resize(static_cast<std::size_t>(k_));
  hamming_to_all(query, classes_.codes.data(), classes_.codes.size(), d.data(), path_);
}

void KMeansPlaceRecognizer::float_all(std::uint64_t query, std::vector<float>& d) const {
  d.resize(static_cast<std::size_t>(k_));
  float_distances(query, w_.data(), base_.data(), static_cast<std::size_t>(k_), d.data());
}

double KMeansPlaceRecognizer::distance(std::uint64_t query, int cls) const {
  const std::size_t c = static_cast<std::size_t>(cls);
  if (binary()) return std::popcount(query ^ classes_.codes.at(c));
  const std::size_t k = static_cast<std::size_t>(k_);
  float s = base_.at(c);
  for (std::uint64_t v = query; v; v &= v - 1) s += w_[static_cast<std::size_t>(std::countr_zero(v)) * k + c];
  return s;
}

void KMeansPlaceRecognizer::rank(std::uint64_t query, std::vector<std::int32_t>& ranking) const {
  const std::size_t k = static_cast<std::size_t>(k_);
  ranking.resize(k);
  if (binary()) {
    thread_local std::vector<std::uint8_t> d;
    hamming_all(query, d);
    const auto h = histogram(d.data(), k);
    std::array<std::uint32_t, kLevels> at{};
    for (int l = 1; l < kLevels; ++l)
      at[static_cast<std::size_t>(l)] = at[static_cast<std::size_t>(l - 1)] + h[static_cast<std::size_t>(l - 1)];
    for (std::size_t c = 0; c < k; ++c) ranking[at[d[c]]++] = static_cast<std::int32_t>(c);
    return;
  }
  thread_local std::vector<float> d;
  thread_local std::vector<std::pair<float, std::int32_t>> pairs;
  float_all(query, d);
  pairs.resize(k);
  for (std::size_t c = 0; c < k; ++c) pairs[c] = {d[c], static_cast<std::int32_t>(c)};
  std::sort(pairs.begin(), pairs.end(), less);
  for (std::size_t c = 0; c < k; ++c) ranking[c] = pairs[c].second;
}

void KMeansPlaceRecognizer::top(std::uint64_t query, int t, std::vector<std::int32_t>& out) const {
  const std::size_t k = static_cast<std::size_t>(k_);
  const std::size_t want = static_cast<std::size_t>(std::clamp(t, 0, k_));
  out.resize(want);
  if (want == 0) return;
  if (binary()) {
    thread_local std::vector<std::uint8_t> d;
    hamming_all(query, d);
    smallest_by_distance(d.data(), k, want, out.data());
    return;
  }
  thread_local std::vector<float> d;
  float_all(query, d);
  if (want > 64 || want * 16 > k) {
    thread_local std::vector<std::pair<float, std::int32_t>> pairs;
    pairs.resize(k);
    for (std::size_t c = 0; c < k; ++c) pairs[c] = {d[c], static_cast<std::int32_t>(c)};
    std::partial_sort(pairs.begin(), pairs.begin() + static_cast<std::ptrdiff_t>(want), pairs.end(), less);
    for (std::size_t i = 0; i < want; ++i) out[i] = pairs[i].second;
    return;
  }
  // A sorted buffer of the best `want` so far; classes come in index order, so a class
  // enters only when strictly nearer than the current last (ties keep the smaller index).
  std::pair<float, std::int32_t> best[64];
  std::size_t n = 0;
  for (std::size_t c = 0; c < k; ++c) {
    const float dc = d[c];
    if (n == want && !(dc < best[n - 1].first)) continue;
    std::size_t pos = n < want ? n++ : n - 1;
    while (pos > 0 && dc < best[pos - 1].first) {
      best[pos] = best[pos - 1];
      --pos;
    }
    best[pos] = {dc, static_cast<std::int32_t>(c)};
  }
  for (std::size_t i = 0; i < want; ++i) out[i] = best[i].second;
}

}  // namespace amm
