// The a-priori map prepared for 2-point map matching, and the search state of one
// localize() call. Both localizers (RANSAC and the exhaustive reference) are thin loops
// over this engine, so they hypothesise, score, refine and rank identically.
//
// Promise: a MapMatcher is immutable after construction (built once per map: a grid
// hash for inlier lookups and a table of every map pair of length in
// [min_pair_length - tol, max_pair_length + tol], sorted by length). A HypothesisSearch
// keeps the best `max_hypotheses` distinct raw hypotheses seen so far among the
// contenders of the best one (RansacDef::relative_score, score_slack); its early exit
// (stop scoring a hypothesis as soon as it has missed too many landmarks to enter the
// list) never changes the list, only the time taken; nor does the test order (the
// landmarks that hypotheses hit least often first). finish() refines and ranks them.
// On a map whose inlier grid is small and dense (a road, a rectangle: sub-cell masks)
// and a CPU with AVX2, hypotheses are scored four landmarks at a time
// (GridIndex::test_images), the early exit found inside the block that holds it;
// elsewhere, and with set_reference_scoring(true), by the reference loop, one landmark
// at a time. Both keep the same list, count the same tests() and learn the same test
// order, field for field (tests/matching/map_matcher_fast_test.cpp).
#pragma once

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "matching/grid_index.h"
#include "matching/localizer.h"
#include "matching/ransac_def.h"
#include "sim/pole_map.h"

namespace amm {

// The pole positions of a map, in order.
std::vector<Vec2> pole_positions(const PoleMap& map);

// Two map landmarks a < b at distance `length`; (ux, uy) the unit vector from a to b.
struct MapPair {
  float length = 0;
  std::uint32_t a = 0, b = 0;
  float ux = 0, uy = 0;
};

class MapMatcher {
 public:
  // Throws LocalizeError for an empty map, a non-finite or huge (|v| > 1e9 m)
  // coordinate, a bad def, or more than def.max_pairs pairs.
  MapMatcher(std::vector<Vec2> map, const RansacDef& def);

  const RansacDef& def() const { return def_; }
  const std::vector<Vec2>& map() const { return map_; }
  // The inlier index: each landmark filed under the cells within the inlier radius.
  const GridIndex& grid() const { return grid_; }
  // Sorted by (length, a, b).
  const std::vector<MapPair>& pairs() const { return pairs_; }
  // The map pairs whose length lies within pair_tolerance of `length`.
  std::span<const MapPair> pairs_near(double length) const;

  // A map landmark lies within the inlier radius of p.
  bool is_inlier(Vec2 p) const { return grid_.any_within(p, def_.inlier_radius); }
  // The nearest map landmark within the inlier radius of p, or -1.
  int nearest(Vec2 p, double* d2 = nullptr) const { return grid_.nearest(p, def_.inlier_radius, d2); }

  // Score, inliers and RMS of `pose` (theta wrapped) for these local landmarks.
  PoseHypothesis evaluate(const Pose2& pose, const std::vector<Vec2>& local) const;
  // Least-squares refinement of `pose` on its inliers (def.refine_iterations passes).
  PoseHypothesis refine(const Pose2& pose, const std::vector<Vec2>& local) const;

 private:
  RansacDef def_;
  std::vector<Vec2> map_;
  GridIndex grid_;
  std::vector<MapPair> pairs_;
};

// Fewest inliers a contender of a best hypothesis with `best` inliers has, for n local
// landmarks (RansacDef: min_score, relative_score, score_slack).
int contender_floor(const RansacDef& def, int best, std::size_t n);

// Ranks refined hypotheses as HypothesisSearch::finish() does: more inliers first, then
// lower RMS, then (x, y, theta); drops those below contender_floor of the best (or with
// no inliers) and those that place the centroid of `local` where a better one does.
std::vector<PoseHypothesis> rank_hypotheses(std::vector<PoseHypothesis> all, const std::vector<Vec2>& local,
                                            const RansacDef& def);

class HypothesisSearch {
 public:
  // `local` must outlive the search; throws LocalizeError for a non-finite or huge
  // (|v| > 1e9 m) local coordinate. `floor`: a raw hypothesis with fewer inliers is
  // never kept (a caller that needs only hypotheses able to rival a known one, such as
  // the step localizer's rival bound, docs/LOCALIZATION.md); 0 keeps the def's rule alone.
  HypothesisSearch(const MapMatcher& matcher, const std::vector<Vec2>& local, int floor = 0);

  // Local pairs (i < j) of length in [min_pair_length, max_pair_length], in (i, j) order.
  const std::vector<std::pair<int, int>>& local_pairs() const { return local_pairs_; }
  // Hypothesises local i -> a, j -> b and i -> b, j -> a for every map pair (a, b) whose
  // length agrees with |local[i] - local[j]|, and keeps those that enter the list.
  void try_pair(int i, int j);

  int local_count() const { return static_cast<int>(local_.size()); }
  // Inliers of the best raw hypothesis so far (0 before any).
  int best_inliers() const { return best_; }
  // Inliers a new raw hypothesis needs to change the list. Never decreases; every raw
  // hypothesis tried and not kept had fewer (the step localizer's tracking bound,
  // docs/LOCALIZATION.md).
  int threshold() const { return threshold_; }
  std::uint64_t hypotheses_tried() const { return tried_; }
  // Landmark lookups made while scoring hypotheses.
  std::uint64_t tests() const { return tests_; }

  // Whether new searches score with the plain one-landmark-at-a-time loop (the reference)
  // wherever they would score in blocks of four (off by default). The same results
  // either way; for tests and benchmarks. Returns the previous setting. Process-wide; a
  // search keeps the setting it was constructed with.
  static bool reference_scoring();
  static bool set_reference_scoring(bool on);

  // Refines every kept hypothesis, merges those that became the same, drops those below
  // min_score or no longer contenders of the refined best, and ranks: more inliers
  // first, then lower RMS, then (x, y, theta).
  std::vector<PoseHypothesis> finish() const;

 private:
  struct Raw {
    double c, s, tx, ty;  // map = R(c, s) * local + t
    double ix, iy;        // image of the local centroid
    int inliers;
  };
  template <bool kRecord>
  void consider(double c, double s, Vec2 mid_local, Vec2 mid_map);
  template <bool kRecord>
  void consider_reference(double c, double s, Vec2 mid_local, Vec2 mid_map);
  void insert(const Raw& h);
  void update_bounds();
  void reorder();
  int contender_floor(int best) const;
  void scan_pairs(Vec2 ul, Vec2 ml, double len);

  struct Test {
    Vec2 q;  // a local landmark relative to the current pair's midpoint
    int k;   // its index
  };
  const MapMatcher& m_;
  const std::vector<Vec2>& local_;
  std::vector<std::pair<int, int>> local_pairs_;
  std::vector<int> order_;       // test order: the landmarks hit least often so far first
  std::vector<int> prior_;       // rank in the first order (isolated first), breaks ties
  std::vector<Test> others_;     // the landmarks not in the current pair, in test order
  std::vector<double> qx_, qy_;  // others_' q by coordinate, zero-padded to whole blocks of 4
  // Scoring through GridIndex::test_images: not reference_scoring() at construction, and
  // its AVX2 path on a map grid with sub-cell masks (elsewhere it is not faster).
  bool blocks_ = false;
  // Lookups and hits per landmark (folded in after each pair) and per position in
  // others_ (current pair), from a sample of the hypotheses.
  std::vector<std::uint64_t> k_tests_, k_hits_;
  std::vector<std::uint32_t> pos_tests_, pos_hits_;
  Vec2 centroid_;
  int capacity_ = 1;
  int min_inliers_ = 0;  // from min_score and the caller's floor
  double relative_ = 0;  // relative_score
  int slack_ = 0;        // score_slack
  int best_ = 0;
  int threshold_ = 0;  // inliers a new hypothesis needs to change the list
  double merge_d2_ = 0, merge_cos_ = 1;
  std::uint64_t tried_ = 0;
  std::uint64_t tests_ = 0;  // lookups
  std::vector<Raw> list_;
};

}  // namespace amm
