// vpr/place_classes.h: clustering by both engines (build_place_classes).
#include "vpr/place_classes.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numeric>
#include <string>

#include "core/atomic_file.h"
#include "core/rng.h"
#include "tests/support/vpr_data.h"
#include "vpr/kmajority.h"
#include "vpr/kmeans_recognizer.h"

using namespace amm;
using namespace amm::test;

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
        for (const std::uint64_t c : data.centres) exact_centres += std::count(pc.codes.begin(), pc.codes.end(), c) > 0;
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
    codes.push_back(
        flip_bits(base[static_cast<std::size_t>(rng.below(base.size()))], static_cast<int>(rng.below(6)), rng));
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
