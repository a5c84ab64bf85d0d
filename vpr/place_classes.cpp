#include "vpr/place_classes.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>
#include <string>
#include <unordered_set>

#include "core/cancel.h"
#include "core/enum_names.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "vpr/faiss_kmeans.h"
#include "vpr/hamming.h"
#include "vpr/kmajority.h"

namespace amm {

namespace {

constexpr std::uint64_t kFnvOffset = 0xcbf29ce484222325ULL;
constexpr std::uint64_t kFnvPrime = 0x100000001b3ULL;

void fnv_bytes(std::uint64_t& h, std::uint64_t v, int bytes) {
  for (int b = 0; b < bytes; ++b) {
    h ^= (v >> (8 * b)) & 0xffu;
    h *= kFnvPrime;
  }
}

// Uniformly chosen m of n indices without replacement (partial Fisher-Yates), ascending.
std::vector<std::size_t> subsample_indices(std::size_t n, std::size_t m, Rng& rng) {
  std::vector<std::size_t> idx(n);
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t j = i + static_cast<std::size_t>(rng.below(n - i));
    std::swap(idx[i], idx[j]);
  }
  idx.resize(m);
  std::sort(idx.begin(), idx.end());
  return idx;
}

// k-means++ seeding on Hamming distance: the first centre is a uniformly drawn
// descriptor, each next one a descriptor drawn with probability proportional to D^2, D
// the Hamming distance to the nearest centre chosen so far. Weights are integers, so the
// draw is exact. A descriptor equal to a chosen centre has weight 0: the centres are
// distinct codes (there are more distinct codes than K, so the total weight stays > 0).
std::vector<std::uint64_t> seed_kmeanspp(const std::vector<std::uint64_t>& x, int k, Rng& rng) {
  // The weights live in blocks with running sums, so a draw scans the block sums and
  // then one block (the same pick as a scan over all prefix sums, far fewer steps).
  constexpr std::size_t kBlock = 1024;
  const std::size_t n = x.size();
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<std::uint64_t> centres;
  centres.reserve(static_cast<std::size_t>(k));
  std::vector<std::uint8_t> nearest(n), d(n);
  std::vector<std::uint64_t> block_sum(blocks, 0);
  centres.push_back(x[static_cast<std::size_t>(rng.below(n))]);
  hamming_to_all(centres.back(), x.data(), n, nearest.data());
  std::uint64_t total = 0;
  for (std::size_t b = 0; b < blocks; ++b) {
    std::uint64_t s = 0;
    for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i)
      s += std::uint32_t{nearest[i]} * nearest[i];
    block_sum[b] = s;
    total += s;
  }
  while (static_cast<int>(centres.size()) < k) {
    if ((centres.size() & 255u) == 0) throw_if_cancelled();
    if (total == 0) throw VprError("k-means++ seeding ran out of distinct descriptors (internal error)");
    // The descriptor i with the smallest prefix sum of weights (0..i) above r.
    const std::uint64_t r = rng.below(total);
    std::uint64_t acc = 0;
    std::size_t b = 0;
    while (b < blocks && acc + block_sum[b] <= r) acc += block_sum[b++];
    std::size_t pick = n;
    for (std::size_t i = b * kBlock; b < blocks && i < std::min(n, (b + 1) * kBlock); ++i) {
      acc += std::uint32_t{nearest[i]} * nearest[i];
      if (acc > r) {
        pick = i;
        break;
      }
    }
    if (pick == n) throw VprError("k-means++ seeding: weights out of step (internal error)");
    const std::uint64_t c = x[pick];
    centres.push_back(c);
    hamming_to_all(c, x.data(), n, d.data());
    total = 0;
    for (std::size_t bb = 0; bb < blocks; ++bb) {
      const std::size_t end = std::min(n, (bb + 1) * kBlock);
      std::uint32_t s = 0;  // at most 1024 * 64^2
      for (std::size_t i = bb * kBlock; i < end; ++i) {
        const std::uint8_t m = std::min(nearest[i], d[i]);
        nearest[i] = m;
        s += std::uint32_t{m} * m;
      }
      block_sum[bb] = s;
      total += s;
    }
  }
  return centres;
}

// Distinct random samples: descriptors in a uniformly random order (Fisher-Yates drawn
// lazily), skipping codes already taken, until K codes are taken. Frequent codes are
// therefore more likely centres, as in Forgy's method.
std::vector<std::uint64_t> seed_random(const std::vector<std::uint64_t>& x, int k, Rng& rng) {
  const std::size_t n = x.size();
  std::vector<std::size_t> idx(n);
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  std::vector<std::uint64_t> centres;
  centres.reserve(static_cast<std::size_t>(k));
  std::unordered_set<std::uint64_t> taken;
  taken.reserve(static_cast<std::size_t>(k) * 2);
  for (std::size_t i = 0; i < n && static_cast<int>(centres.size()) < k; ++i) {
    const std::size_t j = i + static_cast<std::size_t>(rng.below(n - i));
    std::swap(idx[i], idx[j]);
    const std::uint64_t c = x[idx[i]];
    if (taken.insert(c).second) centres.push_back(c);
  }
  if (static_cast<int>(centres.size()) < k)
    throw VprError("random seeding ran out of distinct descriptors (internal error)");
  return centres;
}

std::vector<std::uint64_t> kmajority(const std::vector<std::uint64_t>& x, std::vector<std::uint64_t> centres,
                                     int iterations, int threads, PlaceClassesStats& stats, ProgressBar* progress) {
  std::vector<std::int32_t> cls(x.size(), -1);
  for (int it = 0; it < iterations; ++it) {
    throw_if_cancelled();
    const std::size_t changed = kmajority_assign(x, centres, cls, threads);
    stats.iterations = it + 1;
    if (it > 0 && changed == 0) {
      // Same assignment as the last update: the update would reproduce the centres.
      stats.converged = true;
      if (progress) progress->advance(static_cast<std::size_t>(iterations - it));
      break;
    }
    const std::vector<std::uint32_t> size = kmajority_update(x, cls, centres);
    const KMajorityReseed r = kmajority_reseed(x, cls, size, centres);
    stats.reseeded += r.reseeded;
    stats.unfilled += r.unfilled;
    if (progress) progress->advance();
  }
  return centres;
}

std::vector<float> to_floats(const std::vector<std::uint64_t>& codes) {
  std::vector<float> out(codes.size() * PlaceClasses::kDims);
  for (std::size_t i = 0; i < codes.size(); ++i)
    for (int b = 0; b < PlaceClasses::kDims; ++b)
      out[i * PlaceClasses::kDims + static_cast<std::size_t>(b)] = static_cast<float>((codes[i] >> b) & 1u);
  return out;
}

}  // namespace

namespace {
constexpr EnumName<PlaceEngine> kEngineNames[] = {{PlaceEngine::KMajority, "kmajority"}, {PlaceEngine::Faiss, "faiss"}};
constexpr EnumName<PlaceInit> kInitNames[] = {{PlaceInit::KMeansPlusPlus, "kmeans++"}, {PlaceInit::Random, "random"}};
}  // namespace

const char* place_engine_name(PlaceEngine engine) { return name_of(kEngineNames, engine); }

PlaceEngine parse_place_engine(std::string_view name) {
  if (const auto e = value_of(kEngineNames, name)) return *e;
  throw VprError("unknown place-classes engine '" + std::string(name) + "' (expected " + names_list(kEngineNames) +
                 ")");
}

const char* place_init_name(PlaceInit init) { return name_of(kInitNames, init); }

PlaceInit parse_place_init(std::string_view name) {
  if (const auto e = value_of(kInitNames, name)) return *e;
  throw VprError("unknown place-classes init '" + std::string(name) + "' (expected " + names_list(kInitNames) + ")");
}

std::uint64_t PlaceClasses::hash() const {
  std::uint64_t h = kFnvOffset;
  fnv_bytes(h, static_cast<std::uint32_t>(engine), 4);
  fnv_bytes(h, static_cast<std::uint32_t>(size()), 4);
  for (const std::uint64_t c : codes) fnv_bytes(h, c, 8);
  for (const float f : centres) fnv_bytes(h, std::bit_cast<std::uint32_t>(f), 4);
  return h;
}

void validate_place_classes(const PlaceClasses& classes) {
  switch (classes.engine) {
    case PlaceEngine::KMajority:
      if (classes.codes.empty()) throw VprError("place classes: no classes");
      if (!classes.centres.empty()) throw VprError("place classes: kmajority classes must not have float centres");
      break;
    case PlaceEngine::Faiss:
      if (classes.centres.empty()) throw VprError("place classes: no classes");
      if (!classes.codes.empty()) throw VprError("place classes: faiss classes must not have binary codes");
      if (classes.centres.size() % PlaceClasses::kDims != 0)
        throw VprError("place classes: " + std::to_string(classes.centres.size()) +
                       " float values is not a multiple of 64");
      for (const float f : classes.centres)
        if (!std::isfinite(f)) throw VprError("place classes: a centre is not finite");
      break;
    default:
      throw VprError("place classes: unknown engine " + std::to_string(static_cast<std::uint32_t>(classes.engine)));
  }
  if (classes.codes.size() > 0x7fffffffu || classes.centres.size() / PlaceClasses::kDims > 0x7fffffffu)
    throw VprError("place classes: too many classes");
}

void PlaceClassesDef::validate() const {
  if (classes < 1) throw VprError("place classes: classes must be >= 1, got " + std::to_string(classes));
  if (iterations < 0) throw VprError("place classes: iterations must be >= 0, got " + std::to_string(iterations));
  if (max_descriptors < 1)
    throw VprError("place classes: max_descriptors must be >= 1, got " + std::to_string(max_descriptors));
  if (engine != PlaceEngine::KMajority && engine != PlaceEngine::Faiss) throw VprError("place classes: unknown engine");
  if (init != PlaceInit::KMeansPlusPlus && init != PlaceInit::Random) throw VprError("place classes: unknown init");
}

PlaceClasses build_place_classes(const std::vector<std::uint64_t>& descriptors, const PlaceClassesDef& def, Rng& rng,
                                 int threads, PlaceClassesStats* stats_out, ProgressBar* progress) {
  def.validate();
  if (descriptors.empty()) throw VprError("place classes: no descriptors to cluster");

  PlaceClassesStats stats;
  std::vector<std::uint64_t> x;
  const std::size_t cap = static_cast<std::size_t>(def.max_descriptors);
  if (descriptors.size() > cap) {
    const std::vector<std::size_t> idx = subsample_indices(descriptors.size(), cap, rng);
    x.reserve(cap);
    for (const std::size_t i : idx) x.push_back(descriptors[i]);
  } else {
    x = descriptors;
  }
  stats.descriptors = x.size();

  std::vector<std::uint64_t> distinct = x;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  stats.distinct = distinct.size();

  PlaceClasses out;
  out.engine = def.engine;
  if (distinct.size() <= static_cast<std::size_t>(def.classes)) {
    // Every distinct code is its own class: zero quantization error, no iterations.
    stats.classes = static_cast<int>(distinct.size());
    stats.converged = true;
    if (def.engine == PlaceEngine::KMajority) {
      out.codes = std::move(distinct);
    } else {
      out.centres = to_floats(distinct);
    }
    if (progress) progress->advance(static_cast<std::size_t>(def.iterations));
  } else {
    const int k = def.classes;
    stats.classes = k;
    std::vector<std::uint64_t> init =
        def.init == PlaceInit::KMeansPlusPlus ? seed_kmeanspp(x, k, rng) : seed_random(x, k, rng);
    if (def.engine == PlaceEngine::KMajority) {
      out.codes = kmajority(x, std::move(init), def.iterations, threads, stats, progress);
    } else {
      // faiss's own seed only drives its subsampling and its seeding, both of which we
      // do ourselves; it is still drawn from our Rng so nothing is left unseeded.
      const auto faiss_seed = static_cast<std::int32_t>(rng.next_u64() & 0x7fffffffu);
      out.centres = faiss_lloyd(to_floats(x), x.size(), to_floats(init), k, def.iterations, resolve_threads(threads),
                                faiss_seed, stats, progress);
    }
  }
  if (stats_out) *stats_out = stats;
  return out;
}

}  // namespace amm
