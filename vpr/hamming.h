// Hamming distances between one 64-bit code and many (the inner loop of k-majority
// clustering and of binary ranking), and the exact selection of the smallest distances.
//
// Promise: every function gives the same result on every path. Paths:
//   Portable  std::popcount compiled for the baseline x86-64 target (without
//             -march=native GCC calls libgcc's bit-twiddling __popcountdi2);
//   Hardware  the same code compiled with __attribute__((target("popcnt"))): one POPCNT
//             instruction per code;
//   Avx512    AVX-512 VPOPCNTQ, eight codes per instruction.
// best_popcount_path() picks the fastest one the CPU supports (checked once at run time);
// asking for a path the CPU lacks falls back to the next slower one.
#pragma once

#include <cstddef>
#include <cstdint>

namespace amm {

enum class PopcountPath { Portable = 0, Hardware = 1, Avx512 = 2 };

PopcountPath best_popcount_path();
// The path actually used for a request on this CPU.
PopcountPath effective_popcount_path(PopcountPath requested);
const char* popcount_path_name(PopcountPath path);

// out[j] = popcount(q ^ codes[j]) for j in [0, n).
void hamming_to_all(std::uint64_t q, const std::uint64_t* codes, std::size_t n, std::uint8_t* out,
                    PopcountPath path = best_popcount_path());

struct NearestCode {
  std::int32_t index = -1;  // -1 only when n == 0
  int distance = 65;
};

// The code nearest to q; among equally near codes the one with the smallest index.
NearestCode nearest_code(std::uint64_t q, const std::uint64_t* codes, std::size_t n,
                         PopcountPath path = best_popcount_path());

// The min(t, n) indices j with the smallest d[j] (values 0..64), ordered by (d[j], j):
// written to out[0..min(t, n)). O(n): the distance levels from the minimum up are counted
// with SIMD compares until t indices are covered, then one pass collects them.
void smallest_by_distance(const std::uint8_t* d, std::size_t n, std::size_t t, std::int32_t* out);

}  // namespace amm
