// Place classes: a k-means codebook over 64-bit descriptor codes.
//
// Promise: build_place_classes() is a pure function of (descriptors, def, the Rng's state):
// the same inputs give the same classes (same hash()) for any thread count. Two engines:
//   kmajority  exact binary k-majority: Hamming assignment by popcount (ties: the
//              smallest class index), per-bit majority update (a bit with exactly half
//              the members set keeps the centre's previous value). Centres are codes.
//   faiss      faiss::Clustering (Lloyd k-means, squared L2) on the codes as 0/1 float
//              vectors; centres stay float (K x 64).
// Both start from the same seeding (k-means++ with Hamming distance D, weight D^2, or
// distinct random samples), drawn from our Rng. With fewer distinct codes than
// def.classes, K is the number of distinct codes and the centres are those codes in
// ascending order (no iterations). Empty clusters: kmajority re-seeds them (see
// build_place_classes); faiss splits a large cluster as faiss does. docs/VPR.md has all
// decisions. Files: save_place_classes() / load_place_classes(), a small checksummed
// binary format; every defect of a file is a VprError naming the file and the defect
// (a file that cannot be read or written at all: the IoError of core/atomic_file.h).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/rng.h"
#include "vpr/error.h"

namespace amm {

class ProgressBar;

enum class PlaceEngine : std::uint32_t { KMajority = 0, Faiss = 1 };
enum class PlaceInit : std::uint32_t { KMeansPlusPlus = 0, Random = 1 };

// "kmajority" / "faiss"; "kmeans++" / "random". Parsing throws VprError listing the choices.
const char* place_engine_name(PlaceEngine engine);
PlaceEngine parse_place_engine(std::string_view name);
const char* place_init_name(PlaceInit init);
PlaceInit parse_place_init(std::string_view name);

struct PlaceClassesDef {
  int classes = 10000;  // K; fewer when there are fewer distinct descriptors
  int iterations = 20;  // Lloyd iterations at most; stops earlier when nothing changes
  // kmajority is the default: exact on binary codes, its centres are codes (ranking is a
  // popcount), faster than faiss here and deterministic for any thread count
  // (docs/PERFORMANCE.md, docs/VPR.md).
  PlaceEngine engine = PlaceEngine::KMajority;
  PlaceInit init = PlaceInit::KMeansPlusPlus;
  // More descriptors than this are subsampled uniformly without replacement (our Rng).
  int max_descriptors = 100000;
  // Throws VprError unless classes >= 1, iterations >= 0, max_descriptors >= 1 and the
  // engine and init are known (build_place_classes() calls it).
  void validate() const;
};

// The codebook. Exactly one of `codes` (kmajority) and `centres` (faiss) is filled.
struct PlaceClasses {
  static constexpr int kDims = 64;  // bit i of a code <-> component i of a vector

  PlaceEngine engine = PlaceEngine::KMajority;
  std::vector<std::uint64_t> codes;  // K binary centres
  std::vector<float> centres;        // K x 64, row-major

  int size() const {
    return static_cast<int>(engine == PlaceEngine::KMajority ? codes.size() : centres.size() / kDims);
  }
  // FNV-1a 64 over (engine u32, K u32, the centres' little-endian bytes): for
  // regression tests. Independent of the file format version.
  std::uint64_t hash() const;
  bool operator==(const PlaceClasses&) const = default;
};

struct PlaceClassesStats {
  std::size_t descriptors = 0;  // used, after subsampling
  std::size_t distinct = 0;     // distinct codes among them
  int classes = 0;              // K
  int iterations = 0;           // Lloyd iterations run
  bool converged = false;       // stopped because an iteration changed nothing
  int reseeded = 0;             // empty clusters re-seeded (kmajority) or split (faiss), all iterations
  int unfilled = 0;             // kmajority: empty clusters left with their old centre (no candidate)
};

// Clusters `descriptors` into at most def.classes place classes. `threads` as in
// parallel_for (0 = all cores). `progress`, when given, advances once per iteration
// (total def.iterations; the rest at once on early convergence). Throws VprError on an
// empty input or a bad def, Cancelled on Ctrl-C.
PlaceClasses build_place_classes(const std::vector<std::uint64_t>& descriptors, const PlaceClassesDef& def, Rng& rng,
                                 int threads = 1, PlaceClassesStats* stats = nullptr, ProgressBar* progress = nullptr);

// Throws VprError when the classes are malformed (no classes, sizes that do not match
// the engine, non-finite centres).
void validate_place_classes(const PlaceClasses& classes);

// File format (little-endian), version 1:
//   "AMMPLC\0\0" | u32 version | u32 engine | u32 K | u32 dims (64) |
//   K x u64 codes (kmajority) or K x 64 x f32 (faiss) |
//   u64 FNV-1a 64 of every byte before it.
// Written atomically (write_file_atomic).
inline constexpr std::uint32_t kPlaceClassesFormatVersion = 1;
std::string serialize_place_classes(const PlaceClasses& classes);
PlaceClasses deserialize_place_classes(std::string_view bytes, const std::string& name);
void save_place_classes(const std::string& path, const PlaceClasses& classes);
PlaceClasses load_place_classes(const std::string& path);

}  // namespace amm
