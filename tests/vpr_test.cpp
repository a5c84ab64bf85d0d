// vpr/: place classes (both engines), ranking, persistence, reciprocal-rank features.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numeric>
#include <string>
#include <unistd.h>

#include "core/atomic_file.h"
#include "core/rng.h"
#include "vpr/hamming.h"
#include "vpr/kmajority.h"
#include "vpr/kmeans_recognizer.h"
#include "vpr/place_classes.h"
#include "vpr/place_recognizer.h"
#include "vpr/rrf.h"

using namespace amm;

namespace {

std::uint64_t flip_bits(std::uint64_t code, int flips, Rng& rng) {
  // `flips` distinct bit positions.
  std::uint64_t mask = 0;
  while (std::popcount(mask) < flips) mask |= std::uint64_t{1} << rng.below(64);
  return code ^ mask;
}

struct Clustered {
  std::vector<std::uint64_t> centres;
  std::vector<std::uint64_t> codes;
  std::vector<int> label;
};

// `clusters` random centres at least 20 bits apart; `members` descriptors each within
// Hamming distance 3 of their centre.
Clustered make_clustered(int clusters, int members, std::uint64_t seed) {
  Rng rng(seed);
  Clustered c;
  while (static_cast<int>(c.centres.size()) < clusters) {
    const std::uint64_t x = rng.next_u64();
    bool ok = true;
    for (const std::uint64_t y : c.centres) ok &= std::popcount(x ^ y) >= 20;
    if (ok) c.centres.push_back(x);
  }
  for (int m = 0; m < members; ++m) {
    for (int k = 0; k < clusters; ++k) {
      c.codes.push_back(flip_bits(c.centres[static_cast<std::size_t>(k)], static_cast<int>(rng.below(4)), rng));
      c.label.push_back(k);
    }
  }
  return c;
}

std::vector<std::uint64_t> random_codes(std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<std::uint64_t> v(n);
  for (auto& x : v) x = rng.next_u64();
  return v;
}

// Codes with only a few bits set: many equal distances, so tie-breaking is exercised.
std::vector<std::uint64_t> sparse_codes(std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<std::uint64_t> v(n);
  for (auto& x : v) x = flip_bits(0, static_cast<int>(rng.below(4)), rng) & 0xffffull;
  return v;
}

// Brute force: all classes sorted by (distance, index).
std::vector<std::int32_t> brute_rank(const std::vector<double>& dist) {
  std::vector<std::int32_t> r(dist.size());
  std::iota(r.begin(), r.end(), 0);
  std::sort(r.begin(), r.end(), [&](std::int32_t a, std::int32_t b) {
    const double da = dist[static_cast<std::size_t>(a)], db = dist[static_cast<std::size_t>(b)];
    return da < db || (da == db && a < b);
  });
  return r;
}

std::vector<double> hamming_dists(std::uint64_t q, const std::vector<std::uint64_t>& codes) {
  std::vector<double> d;
  for (const std::uint64_t c : codes) d.push_back(std::popcount(q ^ c));
  return d;
}

PlaceClasses binary_classes(std::vector<std::uint64_t> codes) {
  PlaceClasses p;
  p.engine = PlaceEngine::KMajority;
  p.codes = std::move(codes);
  return p;
}

PlaceClasses float_classes(std::vector<float> centres) {
  PlaceClasses p;
  p.engine = PlaceEngine::Faiss;
  p.centres = std::move(centres);
  return p;
}

std::vector<float> random_float_centres(std::size_t k, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<float> v(k * 64);
  for (auto& x : v) x = static_cast<float>(rng.uniform());
  return v;
}

void expect_top_consistent(const PlaceRecognizer& r, std::uint64_t q, const std::vector<std::int32_t>& expect) {
  std::vector<std::int32_t> got;
  r.rank(q, got);
  ASSERT_EQ(got, expect);
  const int k = r.num_classes();
  for (const int t : {-3, 0, 1, 2, 5, 10, 17, 64, 65, 100, k - 1, k, k + 7}) {
    r.top(q, t, got);
    const std::size_t want = static_cast<std::size_t>(std::clamp(t, 0, k));
    ASSERT_EQ(got.size(), want) << "t=" << t;
    ASSERT_TRUE(std::equal(got.begin(), got.end(), expect.begin())) << "t=" << t;
  }
}

// Class-vs-label agreement: purity (each class votes its majority label) and whether
// the map label -> class is one to one.
double purity(const PlaceRecognizer& r, const Clustered& data) {
  std::map<std::pair<int, int>, int> cells;
  std::vector<std::int32_t> top;
  for (std::size_t i = 0; i < data.codes.size(); ++i) {
    r.top(data.codes[i], 1, top);
    ++cells[{top[0], data.label[i]}];
  }
  std::map<int, int> best;
  for (const auto& [key, n] : cells) best[key.first] = std::max(best[key.first], n);
  int sum = 0;
  for (const auto& [cls, n] : best) sum += n;
  return static_cast<double>(sum) / static_cast<double>(data.codes.size());
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("amm_vpr_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

std::string load_error(const std::string& bytes, const std::string& name) {
  const std::string path = temp_path(name);
  write_file_atomic(path, bytes);
  std::string msg;
  try {
    (void)load_place_classes(path);
    msg = "(no error)";
  } catch (const VprError& e) {
    msg = e.what();
  }
  std::filesystem::remove(path);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;  // names the file
  return msg;
}

// FNV-1a 64, as the format defines the checksum (independent re-implementation).
std::uint64_t fnv(const std::string& s, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(s[i]);
    h *= 0x100000001b3ULL;
  }
  return h;
}

void reseal(std::string& s) {
  const std::uint64_t h = fnv(s, s.size() - 8);
  for (int b = 0; b < 8; ++b) s[s.size() - 8 + static_cast<std::size_t>(b)] = static_cast<char>((h >> (8 * b)) & 0xff);
}

PlaceClasses build(const std::vector<std::uint64_t>& codes, PlaceEngine engine, int classes, std::uint64_t seed,
                   int threads = 1, PlaceClassesStats* stats = nullptr, int iterations = 20) {
  PlaceClassesDef def;
  def.engine = engine;
  def.classes = classes;
  def.iterations = iterations;
  Rng rng(seed);
  return build_place_classes(codes, def, rng, threads, stats);
}

}  // namespace

// ---- Hamming kernels ----------------------------------------------------------------

const PopcountPath kPaths[] = {PopcountPath::Portable, PopcountPath::Hardware, PopcountPath::Avx512};

TEST(VprHamming, AllPopcountPathsAgree) {
  // 3001 codes: not a multiple of 8, so the AVX-512 tail is exercised too.
  for (const bool sparse : {false, true}) {
    const auto codes = sparse ? sparse_codes(3001, 1) : random_codes(3001, 1);
    auto queries = sparse ? sparse_codes(60, 2) : random_codes(60, 2);
    queries.push_back(codes[2999]);  // distance 0 in the tail
    queries.push_back(codes[9]);     // distance 0 in the second block
    for (const std::uint64_t q : queries) {
      std::vector<std::uint8_t> ref(codes.size());
      for (std::size_t j = 0; j < codes.size(); ++j) ref[j] = static_cast<std::uint8_t>(std::popcount(q ^ codes[j]));
      const auto first_min = std::min_element(ref.begin(), ref.end());
      for (const PopcountPath p : kPaths) {
        std::vector<std::uint8_t> got(codes.size());
        hamming_to_all(q, codes.data(), codes.size(), got.data(), p);
        ASSERT_EQ(got, ref) << popcount_path_name(p);
        const NearestCode n = nearest_code(q, codes.data(), codes.size(), p);
        ASSERT_EQ(n.distance, *first_min) << popcount_path_name(p);
        ASSERT_EQ(n.index, first_min - ref.begin()) << popcount_path_name(p);  // the first minimum
      }
    }
  }
  for (const PopcountPath p : kPaths) {
    // Short inputs (all tail) and empty input.
    const std::vector<std::uint64_t> few = {5, 4, 6};
    EXPECT_EQ(nearest_code(7, few.data(), few.size(), p).index, 0) << popcount_path_name(p);
    EXPECT_EQ(nearest_code(7, few.data(), 0, p).index, -1);
  }
  EXPECT_STRNE(popcount_path_name(best_popcount_path()), "");
  std::printf("popcount path on this CPU: %s\n", popcount_path_name(best_popcount_path()));
}

TEST(VprHamming, SmallestByDistanceEqualsSort) {
  Rng rng(4);
  for (int trial = 0; trial < 70; ++trial) {
    const std::size_t n = 1 + static_cast<std::size_t>(rng.below(trial < 30 ? 40 : 3000));
    // Narrow (many ties) or wide distance spreads, sometimes far from zero; the last
    // trials descend with the index (the most entries into the running buffer).
    const int lo = static_cast<int>(rng.below(40));
    const int span = 1 + static_cast<int>(rng.below(trial % 3 == 0 ? 3 : 25));
    std::vector<std::uint8_t> d(n);
    for (std::size_t j = 0; j < n; ++j)
      d[j] = trial >= 60 ? static_cast<std::uint8_t>(64 - j * 65 / n)
                         : static_cast<std::uint8_t>(std::min(64, lo + static_cast<int>(rng.below(static_cast<std::uint64_t>(span)))));
    std::vector<double> dd(d.begin(), d.end());
    const auto expect = brute_rank(dd);
    for (const std::size_t t : {std::size_t{0}, std::size_t{1}, std::size_t{3}, std::size_t{10}, std::size_t{32}, std::size_t{33}, n, n + 4}) {
      std::vector<std::int32_t> out(std::min(t, n), -1);
      smallest_by_distance(d.data(), n, t, out.data());
      ASSERT_TRUE(std::equal(out.begin(), out.end(), expect.begin())) << "n=" << n << " t=" << t;
    }
  }
}

TEST(VprHamming, NearestTiesGoToSmallestIndex) {
  const std::vector<std::uint64_t> codes = {0b1100, 0b0011, 0b0101, 0b0011, 0b0000};
  for (const PopcountPath p : kPaths) {
    const NearestCode n = nearest_code(0b0001, codes.data(), codes.size(), p);
    EXPECT_EQ(n.index, 1);  // 0011, 0101, 0011 and 0000 are all at distance 1
    EXPECT_EQ(n.distance, 1);
    EXPECT_EQ(nearest_code(0b0011, codes.data(), codes.size(), p).index, 1);
    EXPECT_EQ(nearest_code(0, codes.data(), 0, p).index, -1);
  }
}

// ---- Ranking ------------------------------------------------------------------------

TEST(VprRanking, BinaryRankAndTopEqualBruteForce) {
  for (const bool sparse : {false, true}) {
    const auto codes = sparse ? sparse_codes(997, 3) : random_codes(997, 3);
    const auto queries = sparse ? sparse_codes(40, 4) : random_codes(40, 4);
    for (const PopcountPath p : kPaths) {
      const KMeansPlaceRecognizer r(binary_classes(codes), p);
      ASSERT_EQ(r.num_classes(), 997);
      for (const std::uint64_t q : queries) {
        const auto expect = brute_rank(hamming_dists(q, codes));
        expect_top_consistent(r, q, expect);
        for (int c = 0; c < 997; c += 97) ASSERT_EQ(r.distance(q, c), std::popcount(q ^ codes[static_cast<std::size_t>(c)]));
      }
    }
  }
}

TEST(VprRanking, BinaryTiesByIndex) {
  const std::uint64_t a = 0xf0f0, b = 0x0f0f;
  const KMeansPlaceRecognizer r(binary_classes({a, a, b, a, b}));
  std::vector<std::int32_t> got;
  r.rank(a, got);
  EXPECT_EQ(got, (std::vector<std::int32_t>{0, 1, 3, 2, 4}));
  r.top(b, 3, got);
  EXPECT_EQ(got, (std::vector<std::int32_t>{2, 4, 0}));
  r.top(0, 5, got);  // all at distance 8
  EXPECT_EQ(got, (std::vector<std::int32_t>{0, 1, 2, 3, 4}));
}

TEST(VprRanking, FloatRankAndTopEqualBruteForce) {
  const std::size_t k = 1500;
  const auto centres = random_float_centres(k, 5);
  const KMeansPlaceRecognizer r(float_classes(centres));
  ASSERT_FALSE(r.binary());
  for (const std::uint64_t q : random_codes(25, 6)) {
    std::vector<double> d(k);
    for (std::size_t c = 0; c < k; ++c) {
      d[c] = r.distance(q, static_cast<int>(c));
      // The documented formula is |q - centre|^2 up to float rounding.
      double l2 = 0;
      for (int i = 0; i < 64; ++i) {
        const double diff = static_cast<double>((q >> i) & 1u) - centres[c * 64 + static_cast<std::size_t>(i)];
        l2 += diff * diff;
      }
      ASSERT_NEAR(d[c], l2, 1e-4);
    }
    expect_top_consistent(r, q, brute_rank(d));
  }
}

TEST(VprRanking, FloatCentresThatAreCodesRankLikeHamming) {
  // 0/1 float centres: the float formula is exact (integer-valued), so the ranking must
  // equal the Hamming ranking of the same codes, ties by index included.
  const auto codes = sparse_codes(600, 7);
  std::vector<float> centres;
  for (const std::uint64_t c : codes)
    for (int i = 0; i < 64; ++i) centres.push_back(static_cast<float>((c >> i) & 1u));
  const KMeansPlaceRecognizer fr(float_classes(centres));
  const KMeansPlaceRecognizer br(binary_classes(codes));
  for (const std::uint64_t q : sparse_codes(30, 8)) {
    std::vector<std::int32_t> a, b;
    fr.rank(q, a);
    br.rank(q, b);
    ASSERT_EQ(a, b);
    fr.top(q, 10, a);
    br.top(q, 10, b);
    ASSERT_EQ(a, b);
    for (int c = 0; c < 600; c += 31) ASSERT_EQ(fr.distance(q, c), br.distance(q, c));
  }
}

TEST(VprRanking, DefaultTopIsAPrefixOfRank) {
  // A recognizer that only implements rank(): the interface's top() must truncate it.
  struct Reverse : PlaceRecognizer {
    int num_classes() const override { return 6; }
    void rank(std::uint64_t, std::vector<std::int32_t>& r) const override { r = {5, 4, 3, 2, 1, 0}; }
  } rev;
  std::vector<std::int32_t> out = {9, 9};
  rev.top(0, 3, out);
  EXPECT_EQ(out, (std::vector<std::int32_t>{5, 4, 3}));
  rev.top(0, 0, out);
  EXPECT_TRUE(out.empty());
  rev.top(0, 99, out);
  EXPECT_EQ(out.size(), 6u);
}

TEST(VprRanking, MalformedClassesAreRejected) {
  EXPECT_THROW(KMeansPlaceRecognizer(binary_classes({})), VprError);
  EXPECT_THROW(KMeansPlaceRecognizer(float_classes(std::vector<float>(63, 0.f))), VprError);
  EXPECT_THROW(KMeansPlaceRecognizer(float_classes(std::vector<float>(64, NAN))), VprError);
  PlaceClasses both = binary_classes({1});
  both.centres.assign(64, 0.f);
  EXPECT_THROW(KMeansPlaceRecognizer{both}, VprError);
}

// ---- Clustering ---------------------------------------------------------------------

TEST(VprClustering, BothEnginesRecoverSeparatedClusters) {
  // 20 centres, 60 members each within Hamming 3. Averaged over seeds so that the
  // assertion is about the algorithm, not one lucky draw.
  for (const PlaceEngine engine : {PlaceEngine::KMajority, PlaceEngine::Faiss}) {
    double sum = 0;
    int exact_centres = 0;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      const Clustered data = make_clustered(20, 60, 100 + seed);
      PlaceClassesStats stats;
      const PlaceClasses pc = build(data.codes, engine, 20, seed, 1, &stats);
      ASSERT_EQ(pc.size(), 20);
      EXPECT_EQ(stats.classes, 20);
      EXPECT_EQ(stats.descriptors, data.codes.size());
      const KMeansPlaceRecognizer r(pc);
      const double p = purity(r, data);
      EXPECT_GE(p, 0.9) << place_engine_name(engine) << " seed " << seed;
      sum += p;
      if (engine == PlaceEngine::KMajority) {
        for (const std::uint64_t c : data.centres)
          exact_centres += std::count(pc.codes.begin(), pc.codes.end(), c) > 0;
      }
    }
    EXPECT_GE(sum / 4, 0.97) << place_engine_name(engine);
    if (engine == PlaceEngine::KMajority) {
      EXPECT_GE(exact_centres, 4 * 18);  // majority recovers the true codes
    }
  }
}

TEST(VprClustering, RandomInitAlsoWorks) {
  const Clustered data = make_clustered(10, 40, 7);
  PlaceClassesDef def;
  def.classes = 10;
  def.init = PlaceInit::Random;
  Rng rng(3);
  const PlaceClasses pc = build_place_classes(data.codes, def, rng);
  EXPECT_EQ(pc.size(), 10);
  EXPECT_GE(purity(KMeansPlaceRecognizer(pc), data), 0.8);
}

TEST(VprClustering, FewerDistinctDescriptorsThanClasses) {
  const std::vector<std::uint64_t> codes = {9, 3, 3, 7, 9, 9, 1, 3};
  for (const PlaceEngine engine : {PlaceEngine::KMajority, PlaceEngine::Faiss}) {
    PlaceClassesStats stats;
    const PlaceClasses pc = build(codes, engine, 10, 1, 1, &stats);
    EXPECT_EQ(pc.size(), 4);
    EXPECT_EQ(stats.distinct, 4u);
    EXPECT_EQ(stats.iterations, 0);
    const std::vector<std::uint64_t> sorted = {1, 3, 7, 9};
    if (engine == PlaceEngine::KMajority) {
      EXPECT_EQ(pc.codes, sorted);
    } else {
      ASSERT_EQ(pc.centres.size(), 4u * 64);
      for (std::size_t c = 0; c < 4; ++c)
        for (int i = 0; i < 64; ++i)
          ASSERT_EQ(pc.centres[c * 64 + static_cast<std::size_t>(i)], static_cast<float>((sorted[c] >> i) & 1u));
    }
  }
  // Exactly K distinct: also one class per code.
  EXPECT_EQ(build(codes, PlaceEngine::KMajority, 4, 1).codes, (std::vector<std::uint64_t>{1, 3, 7, 9}));
}

TEST(VprClustering, MajorityRuleOnAHandCase) {
  // Two groups, K = 2, one iteration from k-means++ seeds. Group A: 0b0000, 0b0001,
  // 0b0011 -> majority 0b0001. Group B (far away): three copies of 0xff00 and one
  // 0xff0f -> majority 0xff00.
  const std::vector<std::uint64_t> codes = {0b0000, 0b0001, 0b0011, 0xff00, 0xff00, 0xff00, 0xff0f};
  PlaceClassesStats stats;
  const PlaceClasses pc = build(codes, PlaceEngine::KMajority, 2, 11, 1, &stats);
  std::vector<std::uint64_t> got = pc.codes;
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, (std::vector<std::uint64_t>{0b0001, 0xff00}));
  EXPECT_TRUE(stats.converged);
  EXPECT_EQ(stats.iterations, 2);  // one update, then an assignment that changes nothing
}

TEST(VprKMajority, AssignTiesAndChanges) {
  const std::vector<std::uint64_t> centres = {0b0110, 0b0011, 0b0101};
  const std::vector<std::uint64_t> x = {0b0111, 0b0001, 0b0110, 0b1000};
  std::vector<std::int32_t> cls(x.size(), -1);
  EXPECT_EQ(kmajority_assign(x, centres, cls, 1), 4u);
  // 0111: distance 1 to all three -> 0; 0001: 0011 and 0101 at 1 -> 1; 0110: itself;
  // 1000: 3 to all -> 0.
  EXPECT_EQ(cls, (std::vector<std::int32_t>{0, 1, 0, 0}));
  EXPECT_EQ(kmajority_assign(x, centres, cls, 1), 0u);
  // Many chunks: the same on two threads.
  const auto big = random_codes(5000, 3);
  const auto cs = random_codes(300, 4);
  std::vector<std::int32_t> a(big.size(), -1), b(big.size(), -1);
  EXPECT_EQ(kmajority_assign(big, cs, a, 1), big.size());
  EXPECT_EQ(kmajority_assign(big, cs, b, 2), big.size());
  EXPECT_EQ(a, b);
}

TEST(VprKMajority, UpdateIsPerBitMajorityWithTiesKeepingTheOldBit) {
  const std::vector<std::uint64_t> x = {0b01, 0b10, 0b11, 0b00, 0xf0, 0xf0, 0xf0, 0x70};
  const std::vector<std::int32_t> cls = {0, 0, 1, 1, 2, 2, 2, 2};
  std::vector<std::uint64_t> centres = {0b01, 0b10, 0x0, 0x1234};
  const auto sizes = kmajority_update(x, cls, centres);
  EXPECT_EQ(sizes, (std::vector<std::uint32_t>{2, 2, 4, 0}));
  EXPECT_EQ(centres[0], 0b01u);  // both bits tied 1:1 -> previous bits (01)
  EXPECT_EQ(centres[1], 0b10u);  // both bits tied 1:1 -> previous bits (10)
  EXPECT_EQ(centres[2], 0xf0u);  // bits 4-6: 4/4, bit 7: 3/4
  EXPECT_EQ(centres[3], 0x1234u);  // empty: unchanged
}

TEST(VprKMajority, ReseedRuleByHand) {
  // Updated centres: 0 = 0x1, 1 = 0xf0, 2 = 0xff00; 3..6 empty (old values kept if unfilled).
  std::vector<std::uint64_t> centres = {0x1, 0xf0, 0xff00, 0xaaaa, 0xbbbb, 0xcccc, 0xdddd};
  const std::vector<std::uint64_t> x = {0x0, 0x1, 0x7, 0xf0, 0xff0f, 0xf1};
  const std::vector<std::int32_t> cls = {0, 0, 0, 2, 2, 1};
  // Distances to own centre: 1, 0, 2, 12, 4, 1 -> candidate order 3, 4, 2, 0, 5 (then 1 at 0).
  const KMajorityReseed r = kmajority_reseed(x, cls, {3, 1, 2, 0, 0, 0, 0}, centres);
  // 3: x3 = 0xf0 is already centre 1 -> skipped; x4 (cluster 2 has 2 members) -> 0xff0f.
  // 4: x2 -> 0x7. 5: x0 -> 0x0 (cluster 0 keeps x1). 6: x5 is the last member of
  // cluster 1 -> skipped; x1 is at distance 0 -> no candidate: unfilled.
  EXPECT_EQ(centres, (std::vector<std::uint64_t>{0x1, 0xf0, 0xff00, 0xff0f, 0x7, 0x0, 0xdddd}));
  EXPECT_EQ(r.reseeded, 3);
  EXPECT_EQ(r.unfilled, 1);
  // No empty cluster: nothing changes.
  std::vector<std::uint64_t> same = {0x1, 0xf0};
  const KMajorityReseed none = kmajority_reseed({0x0, 0xf0}, {0, 1}, {1, 1}, same);
  EXPECT_EQ(same, (std::vector<std::uint64_t>{0x1, 0xf0}));
  EXPECT_EQ(none.reseeded + none.unfilled, 0);
}

TEST(VprClustering, EmptyClustersAreReseededAndEveryClassIsUsedAtConvergence) {
  // Many classes on little structure: centres compete and some clusters empty out.
  int reseeded = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Clustered data = make_clustered(8, 200, 50 + seed);
    PlaceClassesStats stats;
    const PlaceClasses pc = build(data.codes, PlaceEngine::KMajority, 30, seed, 1, &stats, 50);
    reseeded += stats.reseeded;
    EXPECT_EQ(stats.unfilled, 0);
    if (!stats.converged) continue;
    // At convergence the last update had no empty cluster: each class owns a descriptor.
    const KMeansPlaceRecognizer r(pc);
    std::vector<int> owned(30, 0);
    std::vector<std::int32_t> top;
    for (const std::uint64_t c : data.codes) {
      r.top(c, 1, top);
      ++owned[static_cast<std::size_t>(top[0])];
    }
    EXPECT_EQ(std::count(owned.begin(), owned.end(), 0), 0) << "seed " << seed;
    // Centres are distinct codes.
    std::vector<std::uint64_t> s = pc.codes;
    std::sort(s.begin(), s.end());
    EXPECT_EQ(std::unique(s.begin(), s.end()), s.end());
  }
  EXPECT_GT(reseeded, 0);
}

TEST(VprClustering, SubsamplesAboveTheCap) {
  const auto codes = random_codes(1000, 9);
  PlaceClassesDef def;
  def.classes = 10;
  def.max_descriptors = 100;
  PlaceClassesStats stats;
  Rng rng(1);
  const PlaceClasses pc = build_place_classes(codes, def, rng, 1, &stats);
  EXPECT_EQ(stats.descriptors, 100u);
  EXPECT_EQ(pc.size(), 10);
}

TEST(VprClustering, DeterministicForSeedAndThreads) {
  const Clustered data = make_clustered(30, 40, 21);
  for (const PlaceEngine engine : {PlaceEngine::KMajority, PlaceEngine::Faiss}) {
    const std::uint64_t h1 = build(data.codes, engine, 60, 5, 1).hash();
    EXPECT_EQ(build(data.codes, engine, 60, 5, 1).hash(), h1) << place_engine_name(engine);
    EXPECT_EQ(build(data.codes, engine, 60, 5, 2).hash(), h1) << place_engine_name(engine) << " threads 1 vs 2";
    EXPECT_NE(build(data.codes, engine, 60, 6, 1).hash(), h1) << place_engine_name(engine);
  }
}

TEST(VprClustering, RegressionHashKMajority) {
  // Pinned: a change here changes the place classes of every scenario (the RNG, the
  // seeding, the k-majority rules). faiss is not pinned: its floats depend on the BLAS.
  const Clustered data = make_clustered(30, 40, 21);
  PlaceClassesStats stats;
  const PlaceClasses pc = build(data.codes, PlaceEngine::KMajority, 60, 5, 2, &stats);
  EXPECT_EQ(pc.hash(), 0x5af0e6bf0596f3a7ull);
  EXPECT_EQ(stats.iterations, 3);
}

TEST(VprClustering, FaissThreadsDoNotChangeResultsOnALargerRun) {
  // Large enough for faiss's BLAS path (blocks of queries and centroids) and for
  // OpenBLAS to split work over two threads.
  Rng rng(77);
  std::vector<std::uint64_t> base(150), codes;
  for (auto& b : base) b = rng.next_u64();
  for (int i = 0; i < 6000; ++i)
    codes.push_back(flip_bits(base[static_cast<std::size_t>(rng.below(base.size()))], static_cast<int>(rng.below(6)), rng));
  const PlaceClasses one = build(codes, PlaceEngine::Faiss, 300, 3, 1, nullptr, 6);
  const PlaceClasses two = build(codes, PlaceEngine::Faiss, 300, 3, 2, nullptr, 6);
  EXPECT_EQ(one.hash(), two.hash());
  EXPECT_TRUE(one == two);
}

TEST(VprClustering, BadInputsAreErrors) {
  PlaceClassesDef def;
  Rng rng(1);
  EXPECT_THROW(build_place_classes({}, def, rng), VprError);
  def.classes = 0;
  EXPECT_THROW(build_place_classes({1, 2}, def, rng), VprError);
  def = {};
  def.iterations = -1;
  EXPECT_THROW(build_place_classes({1, 2}, def, rng), VprError);
  def = {};
  def.max_descriptors = 0;
  EXPECT_THROW(build_place_classes({1, 2}, def, rng), VprError);
  EXPECT_EQ(parse_place_engine("faiss"), PlaceEngine::Faiss);
  EXPECT_EQ(parse_place_engine(place_engine_name(PlaceEngine::KMajority)), PlaceEngine::KMajority);
  EXPECT_EQ(parse_place_init("random"), PlaceInit::Random);
  EXPECT_EQ(parse_place_init(place_init_name(PlaceInit::KMeansPlusPlus)), PlaceInit::KMeansPlusPlus);
  try {
    parse_place_engine("opencv");
    ADD_FAILURE();
  } catch (const VprError& e) {
    EXPECT_NE(std::string(e.what()).find("kmajority or faiss"), std::string::npos);
  }
  EXPECT_THROW(parse_place_init("kmeans"), VprError);
  EXPECT_EQ(PlaceClassesDef{}.engine, PlaceEngine::KMajority);
  EXPECT_EQ(PlaceClassesDef{}.classes, 10000);
}

// ---- Persistence --------------------------------------------------------------------

TEST(VprPersistence, RoundTripIsByteIdentical) {
  const Clustered data = make_clustered(12, 20, 31);
  for (const PlaceEngine engine : {PlaceEngine::KMajority, PlaceEngine::Faiss}) {
    const PlaceClasses pc = build(data.codes, engine, 12, 2);
    const std::string path = temp_path(std::string("roundtrip_") + place_engine_name(engine));
    save_place_classes(path, pc);
    const std::string bytes = read_file(path);
    EXPECT_EQ(bytes, serialize_place_classes(pc));
    const std::size_t payload = engine == PlaceEngine::KMajority ? 12 * 8 : 12 * 64 * 4;
    EXPECT_EQ(bytes.size(), 24 + payload + 8);
    EXPECT_EQ(bytes.substr(0, 8), std::string("AMMPLC\0\0", 8));
    const PlaceClasses back = load_place_classes(path);
    EXPECT_TRUE(back == pc);
    EXPECT_EQ(back.hash(), pc.hash());
    save_place_classes(path, back);
    EXPECT_EQ(read_file(path), bytes);
    std::filesystem::remove(path);
  }
}

TEST(VprPersistence, HashPinsContent) {
  const PlaceClasses a = binary_classes({1, 2, 3});
  EXPECT_EQ(a.hash(), binary_classes({1, 2, 3}).hash());
  EXPECT_NE(a.hash(), binary_classes({1, 3, 2}).hash());
  EXPECT_NE(a.hash(), binary_classes({1, 2}).hash());
  std::vector<float> c(64, 0.f);
  const std::uint64_t h0 = float_classes(c).hash();
  c[5] = 1e-30f;
  EXPECT_NE(float_classes(c).hash(), h0);
}

TEST(VprPersistence, EachDefectHasItsOwnMessage) {
  const std::string good = serialize_place_classes(binary_classes({11, 22, 33, 44}));
  ASSERT_EQ(good.size(), 24u + 32 + 8);
  for (const std::size_t len : {std::size_t{0}, std::size_t{5}, std::size_t{8}, std::size_t{20}, std::size_t{31},
                                std::size_t{40}, good.size() - 8, good.size() - 1}) {
    const std::string msg = load_error(good.substr(0, len), "trunc" + std::to_string(len));
    EXPECT_NE(msg.find("truncated"), std::string::npos) << len << ": " << msg;
  }
  std::string bad = good;
  bad[3] = 'X';
  EXPECT_NE(load_error(bad, "magic").find("bad magic"), std::string::npos);
  bad = good;
  bad[8] = 2;  // version 2, checksum resealed so only the version is wrong
  reseal(bad);
  const std::string ver = load_error(bad, "version");
  EXPECT_NE(ver.find("format version 2 is not supported"), std::string::npos) << ver;
  bad = good;
  bad[30] ^= 0x10;  // a payload byte
  const std::string sum = load_error(bad, "flip");
  EXPECT_NE(sum.find("checksum mismatch"), std::string::npos) << sum;
  bad = good;
  bad[12] = 7;
  reseal(bad);
  EXPECT_NE(load_error(bad, "engine").find("unknown engine 7"), std::string::npos);
  bad = good + "xyz";
  EXPECT_NE(load_error(bad, "trailing").find("3 unexpected bytes"), std::string::npos);
  // A float file with a NaN centre (resealed) is rejected by validation.
  std::string fl = serialize_place_classes(float_classes(std::vector<float>(64, 0.5f)));
  fl[24 + 3] = static_cast<char>(0x7f);
  fl[24 + 2] = static_cast<char>(0xc0);
  reseal(fl);
  EXPECT_NE(load_error(fl, "nan").find("not finite"), std::string::npos);
  // A missing file: the IoError of read_file(), naming the file.
  const std::string missing = temp_path("does_not_exist");
  try {
    (void)load_place_classes(missing);
    ADD_FAILURE();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos);
  }
}

// ---- Reciprocal-rank features -------------------------------------------------------

TEST(VprRrf, ValuesAndOrder) {
  const Rrf f = make_rrf({5, 3, 9});
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f.entries[0], (RrfEntry{3, 2}));
  EXPECT_EQ(f.entries[1], (RrfEntry{5, 1}));
  EXPECT_EQ(f.entries[2], (RrfEntry{9, 3}));
  EXPECT_EQ(f.value(5), 1.0);
  EXPECT_EQ(f.value(3), 0.5);
  EXPECT_EQ(f.value(9), 1.0 / 3);
  EXPECT_EQ(f.value(4), 0.0);
  EXPECT_EQ(kRrfUnit, 5342931457063200LL);
  for (int r = 1; r <= kMaxRrfRank; ++r) EXPECT_EQ(kRrfUnit % r, 0) << r;
  EXPECT_TRUE(make_rrf({}).entries.empty());
}

TEST(VprRrf, L1ByHand) {
  const Rrf a = make_rrf({1, 2, 3});
  EXPECT_EQ(l1(a, a), 0.0);
  EXPECT_EQ(l1_units(a, a), 0);
  // Disjoint: the sum of both.
  const Rrf b = make_rrf({4, 5});
  EXPECT_EQ(l1_units(a, b), kRrfUnit + kRrfUnit / 2 + kRrfUnit / 3 + kRrfUnit + kRrfUnit / 2);
  EXPECT_DOUBLE_EQ(l1(a, b), 1 + 0.5 + 1.0 / 3 + 1 + 0.5);
  // Partial overlap: 1 and 2 swap ranks, 3 only in a, 4 only in c.
  const Rrf c = make_rrf({2, 1, 4});
  EXPECT_EQ(l1_units(a, c), kRrfUnit / 2 + kRrfUnit / 2 + kRrfUnit / 3 + kRrfUnit / 3);
  EXPECT_DOUBLE_EQ(l1(a, c), 5.0 / 3);
  EXPECT_EQ(l1_units(a, c), l1_units(c, a));
  // Against an empty feature: the feature's own sum.
  EXPECT_EQ(l1_units(a, make_rrf({})), kRrfUnit * 11 / 6);
  // T = 10 disjoint: 2 * H_10 = 7381/1260.
  std::vector<std::int32_t> x(10), y(10);
  std::iota(x.begin(), x.end(), 0);
  std::iota(y.begin(), y.end(), 100);
  EXPECT_EQ(l1_units(make_rrf(x), make_rrf(y)), kRrfUnit / 1260 * 7381);
  EXPECT_DOUBLE_EQ(l1(make_rrf(x), make_rrf(y)), 7381.0 / 1260);
}

TEST(VprRrf, ExactAtTheNnqlThreshold) {
  // Both lists share ranks 1, 4 and 5; ranks 2, 3 and 6 hold different classes:
  // L1 = 2 (1/2 + 1/3 + 1/6) = 2 exactly, which the unit form gets exactly.
  const Rrf a = make_rrf({0, 1, 2, 3, 4, 5});
  const Rrf b = make_rrf({0, 11, 12, 3, 4, 15});
  EXPECT_EQ(l1_units(a, b), 2 * kRrfUnit);
  EXPECT_EQ(l1(a, b), 2.0);
  // One rank-1 swap with an outsider: exactly 2 as well; one more difference: above.
  EXPECT_EQ(l1_units(make_rrf({7, 1, 2}), make_rrf({8, 1, 2})), 2 * kRrfUnit);
  EXPECT_GT(l1_units(make_rrf({7, 1, 2}), make_rrf({8, 2, 1})), 2 * kRrfUnit);
}

TEST(VprRrf, FromARecognizerAndErrors) {
  const auto codes = random_codes(200, 12);
  const KMeansPlaceRecognizer r(binary_classes(codes));
  std::vector<std::int32_t> top;
  r.top(codes[17], 10, top);
  const Rrf f = make_rrf(r, codes[17]);
  EXPECT_EQ(f, make_rrf(top));
  EXPECT_EQ(f.value(17), 1.0);  // the query is centre 17 itself
  EXPECT_EQ(make_rrf(r, codes[17], RrfDef{3}).size(), 3u);
  EXPECT_THROW(make_rrf(r, codes[17], RrfDef{0}), VprError);
  EXPECT_THROW(make_rrf(r, codes[17], RrfDef{41}), VprError);
  EXPECT_THROW(make_rrf({1, 2, 1}), VprError);
  EXPECT_THROW(make_rrf({-1}), VprError);
  EXPECT_THROW(make_rrf(std::vector<std::int32_t>(41, 0)), VprError);
}
