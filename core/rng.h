// Seeded random numbers with our own distributions.
//
// Promise: for the same seed, every draw is the same on every machine and with
// every standard library (std:: distributions are not used anywhere). Streams are
// named by (seed, stage, index), so work split over threads in any order draws the
// same numbers as work done in sequence.
#pragma once

#include <cstdint>
#include <string_view>

namespace amm {

// SplitMix64 step: a good 64-bit mixer, used to seed and to derive streams.
std::uint64_t splitmix64(std::uint64_t& state);

// 64-bit FNV-1a of a string: stage names become stream keys.
std::uint64_t hash_name(std::string_view name);

// xoshiro256** generator with uniform, integer and normal draws.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0);

  // The stream for one unit of work: (scenario seed, stage name, index).
  static Rng stream(std::uint64_t seed, std::string_view stage, std::uint64_t index);

  std::uint64_t next_u64();
  // Uniform in [0, 1) with 53 random bits.
  double uniform();
  // Uniform in [lo, hi).
  double uniform(double lo, double hi);
  // Uniform integer in [0, n), unbiased; n must be > 0.
  std::uint64_t below(std::uint64_t n);
  // Uniform integer in [lo, hi], inclusive; lo <= hi.
  std::int64_t integer(std::int64_t lo, std::int64_t hi);
  // true with probability p.
  bool bernoulli(double p);
  // Normal with mean and standard deviation (Box-Muller; the spare is kept).
  double normal(double mean = 0.0, double stddev = 1.0);

 private:
  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace amm
