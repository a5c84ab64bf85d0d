#include "vpr/hamming.h"

#include <algorithm>
#include <array>
#include <bit>

#if defined(__x86_64__)
#include <immintrin.h>
#define AMM_X86 1
#else
#define AMM_X86 0
#endif

namespace amm {

namespace {

// The scalar kernels are written once and instantiated twice: always_inline makes the
// compiler expand them inside each wrapper, so the popcount builtin is lowered with the
// wrapper's target (POPCNT instruction or the generic sequence).
[[gnu::always_inline]] inline void to_all_kernel(std::uint64_t q, const std::uint64_t* codes, std::size_t n,
                                                 std::uint8_t* out) {
  for (std::size_t j = 0; j < n; ++j) out[j] = static_cast<std::uint8_t>(std::popcount(q ^ codes[j]));
}

[[gnu::always_inline]] inline NearestCode nearest_kernel(std::uint64_t q, const std::uint64_t* codes, std::size_t n) {
  NearestCode best;
  for (std::size_t j = 0; j < n; ++j) {
    const int d = std::popcount(q ^ codes[j]);
    if (d < best.distance) {
      best.distance = d;
      best.index = static_cast<std::int32_t>(j);
      if (d == 0) break;  // nothing can beat it, and later indices lose ties
    }
  }
  return best;
}

void to_all_portable(std::uint64_t q, const std::uint64_t* codes, std::size_t n, std::uint8_t* out) {
  to_all_kernel(q, codes, n, out);
}
NearestCode nearest_portable(std::uint64_t q, const std::uint64_t* codes, std::size_t n) {
  return nearest_kernel(q, codes, n);
}

#if AMM_X86
__attribute__((target("popcnt"))) void to_all_popcnt(std::uint64_t q, const std::uint64_t* codes, std::size_t n,
                                                     std::uint8_t* out) {
  to_all_kernel(q, codes, n, out);
}
__attribute__((target("popcnt"))) NearestCode nearest_popcnt(std::uint64_t q, const std::uint64_t* codes,
                                                             std::size_t n) {
  return nearest_kernel(q, codes, n);
}

#define AMM_AVX512 __attribute__((target("popcnt,avx512f,avx512vpopcntdq")))

AMM_AVX512 void to_all_avx512(std::uint64_t q, const std::uint64_t* codes, std::size_t n, std::uint8_t* out) {
  const __m512i qv = _mm512_set1_epi64(static_cast<long long>(q));
  std::size_t j = 0;
  for (; j + 8 <= n; j += 8) {
    const __m512i x = _mm512_xor_si512(_mm512_loadu_si512(codes + j), qv);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out + j), _mm512_maskz_cvtepi64_epi8(0xff, _mm512_popcnt_epi64(x)));
  }
  for (; j < n; ++j) out[j] = static_cast<std::uint8_t>(std::popcount(q ^ codes[j]));
}

AMM_AVX512 NearestCode nearest_avx512(std::uint64_t q, const std::uint64_t* codes, std::size_t n) {
  // Four independent accumulators (32 codes a step) so the compare-and-keep chains
  // overlap. Each lane keeps the smallest distance it saw and the first index reaching
  // it; the answer is the smallest index among the lanes holding the overall minimum.
  const __m512i qv = _mm512_set1_epi64(static_cast<long long>(q));
  const __m512i zero = _mm512_setzero_si512();
  const __m512i step = _mm512_set1_epi64(32);
  __m512i best[4], best_idx[4], idx[4];
  for (int a = 0; a < 4; ++a) {
    best[a] = _mm512_set1_epi64(65);
    best_idx[a] = _mm512_set1_epi64(-1);
    idx[a] = _mm512_add_epi64(_mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7), _mm512_set1_epi64(8 * a));
  }
  std::size_t j = 0;
  bool found_zero = false;
  for (; j + 32 <= n && !found_zero; j += 32) {
    __mmask8 zeros = 0;
    for (int a = 0; a < 4; ++a) {
      const __m512i d = _mm512_popcnt_epi64(_mm512_xor_si512(_mm512_loadu_si512(codes + j + 8 * a), qv));
      const __mmask8 lt = _mm512_cmplt_epi64_mask(d, best[a]);
      best[a] = _mm512_mask_mov_epi64(best[a], lt, d);
      best_idx[a] = _mm512_mask_mov_epi64(best_idx[a], lt, idx[a]);
      idx[a] = _mm512_add_epi64(idx[a], step);
      zeros |= _mm512_cmpeq_epi64_mask(d, zero);
    }
    found_zero = zeros != 0;  // no later index can beat a zero
  }
  NearestCode out;
  alignas(64) std::int64_t bd[8], bi[8];
  for (int a = 0; a < 4; ++a) {
    _mm512_store_si512(bd, best[a]);
    _mm512_store_si512(bi, best_idx[a]);
    for (int l = 0; l < 8; ++l) {
      if (bi[l] < 0) continue;
      if (bd[l] < out.distance || (bd[l] == out.distance && bi[l] < out.index)) {
        out.distance = static_cast<int>(bd[l]);
        out.index = static_cast<std::int32_t>(bi[l]);
      }
    }
  }
  if (found_zero) return out;
  for (; j < n; ++j) {  // the tail (fewer than 32): indices above all lanes'
    const int d = std::popcount(q ^ codes[j]);
    if (d < out.distance) {
      out.distance = d;
      out.index = static_cast<std::int32_t>(j);
      if (d == 0) break;
    }
  }
  return out;
}
#endif

struct Cpu {
  bool popcnt = false;
  bool avx512 = false;
};

const Cpu& cpu() {
  static const Cpu c = [] {
    Cpu r;
#if AMM_X86
    __builtin_cpu_init();
    r.popcnt = __builtin_cpu_supports("popcnt") != 0;
    r.avx512 = r.popcnt && __builtin_cpu_supports("avx512f") != 0 && __builtin_cpu_supports("avx512vpopcntdq") != 0;
#endif
    return r;
  }();
  return c;
}

// Indices j with d[j] <= cut (unsigned bytes), in ascending order, passed to f(j) until
// f returns false. SSE2 (the x86-64 baseline) tests 16 bytes at a time.
template <class F>
void for_each_at_most(const std::uint8_t* d, std::size_t n, std::uint8_t cut, F&& f) {
  std::size_t j = 0;
#if AMM_X86
  const __m128i cv = _mm_set1_epi8(static_cast<char>(cut));
  for (; j + 16 <= n; j += 16) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(d + j));
    // v <= cut  <=>  max(v, cut) == cut
    unsigned m = static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(v, cv), cv)));
    for (; m; m &= m - 1)
      if (!f(j + static_cast<std::size_t>(std::countr_zero(m)))) return;
  }
#endif
  for (; j < n; ++j)
    if (d[j] <= cut && !f(j)) return;
}

// Counting sort: a histogram of the 65 levels gives the level `cut` at which t indices
// are covered; one pass places the indices below it and the first ones at it. O(n) for
// any t and any distribution.
void smallest_by_histogram(const std::uint8_t* d, std::size_t n, std::size_t t, std::int32_t* out) {
  constexpr int kLevels = 65;
  std::size_t h4[4][kLevels] = {};
  std::size_t j = 0;
  for (; j + 4 <= n; j += 4) {  // four counters: no store-to-load chain on repeated levels
    ++h4[0][d[j]];
    ++h4[1][d[j + 1]];
    ++h4[2][d[j + 2]];
    ++h4[3][d[j + 3]];
  }
  for (; j < n; ++j) ++h4[0][d[j]];
  std::array<std::size_t, kLevels + 1> at{};
  std::size_t below = 0;
  int cut = 0;
  for (;; ++cut) {
    const std::size_t c = h4[0][cut] + h4[1][cut] + h4[2][cut] + h4[3][cut];
    at[static_cast<std::size_t>(cut)] = below;
    if (below + c >= t) break;
    below += c;
  }
  std::size_t take = t - below;  // slots at level `cut`
  std::size_t left = t;
  const auto ucut = static_cast<std::uint8_t>(cut);
  for_each_at_most(d, n, ucut, [&](std::size_t i) {
    const std::uint8_t v = d[i];
    if (v < ucut || take) {
      out[at[v]++] = static_cast<std::int32_t>(i);
      if (v == ucut) --take;
      --left;
    }
    return left > 0;
  });
}

}  // namespace

PopcountPath effective_popcount_path(PopcountPath requested) {
  const Cpu& c = cpu();
  if (requested == PopcountPath::Avx512 && !c.avx512) requested = PopcountPath::Hardware;
  if (requested == PopcountPath::Hardware && !c.popcnt) requested = PopcountPath::Portable;
  return requested;
}

PopcountPath best_popcount_path() { return effective_popcount_path(PopcountPath::Avx512); }

const char* popcount_path_name(PopcountPath path) {
  switch (effective_popcount_path(path)) {
    case PopcountPath::Avx512: return "avx512 (VPOPCNTQ)";
    case PopcountPath::Hardware: return "hardware (POPCNT)";
    case PopcountPath::Portable: break;
  }
  return "portable";
}

void hamming_to_all(std::uint64_t q, const std::uint64_t* codes, std::size_t n, std::uint8_t* out, PopcountPath path) {
#if AMM_X86
  switch (effective_popcount_path(path)) {
    case PopcountPath::Avx512: return to_all_avx512(q, codes, n, out);
    case PopcountPath::Hardware: return to_all_popcnt(q, codes, n, out);
    case PopcountPath::Portable: break;
  }
#else
  (void)path;
#endif
  to_all_portable(q, codes, n, out);
}

NearestCode nearest_code(std::uint64_t q, const std::uint64_t* codes, std::size_t n, PopcountPath path) {
#if AMM_X86
  switch (effective_popcount_path(path)) {
    case PopcountPath::Avx512: return nearest_avx512(q, codes, n);
    case PopcountPath::Hardware: return nearest_popcnt(q, codes, n);
    case PopcountPath::Portable: break;
  }
#else
  (void)path;
#endif
  return nearest_portable(q, codes, n);
}

void smallest_by_distance(const std::uint8_t* d, std::size_t n, std::size_t t, std::int32_t* out) {
  t = std::min(t, n);
  if (t == 0) return;
  constexpr std::size_t kBuffer = 32;
  if (t > kBuffer) return smallest_by_histogram(d, n, t, out);
  // One pass with a sorted buffer of the best t so far: an index enters only when
  // strictly nearer than the current t-th (indices come in ascending order, so ties keep
  // the smaller index). Each entry lowers the sum of the buffered distances, so at most
  // 64 t indices ever enter (typically about t ln(n/t)): O(n + 64 t^2) in the worst case.
  struct Entry {
    std::uint8_t d;
    std::int32_t j;
  };
  Entry buf[kBuffer];
  std::size_t m = 0;
  std::size_t start = 0;
  for (; start < n && m < t; ++start) {  // the first t, insertion-sorted
    std::size_t pos = m++;
    while (pos > 0 && buf[pos - 1].d > d[start]) {
      buf[pos] = buf[pos - 1];
      --pos;
    }
    buf[pos] = {d[start], static_cast<std::int32_t>(start)};
  }
  while (start < n && buf[t - 1].d > 0) {
    // Scan from `start` for the first value below the current t-th; after it enters,
    // resume right after it with the new t-th.
    const std::uint8_t worst = buf[t - 1].d;
    const std::uint8_t lim = static_cast<std::uint8_t>(worst - 1);
    std::size_t next = n;
    for_each_at_most(d + start, n - start, lim, [&](std::size_t i) {
      const std::size_t jj = start + i;
      std::size_t pos = t - 1;
      const std::uint8_t v = d[jj];
      while (pos > 0 && buf[pos - 1].d > v) {
        buf[pos] = buf[pos - 1];
        --pos;
      }
      buf[pos] = {v, static_cast<std::int32_t>(jj)};
      next = jj + 1;
      return false;
    });
    if (next == n) break;
    start = next;
  }
  for (std::size_t i = 0; i < t; ++i) out[i] = buf[i].j;
}

}  // namespace amm
