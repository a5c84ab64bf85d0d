// Parameters of 2-point map matching, shared by the RANSAC localizer and the
// exhaustive reference so that the two score, refine and rank in exactly the same way.
//
// Promise: every field has a documented default that suits the paper's setting (ORF
// range 10 m, landmarks estimated to a few centimetres); validate() names the first bad
// field. There is no seed here on purpose: a localizer draws only from the Rng its
// caller passes in, and exactly one number per localize() call (it seeds its own
// generator with it), so the caller's stream does not depend on how many iterations
// the adaptive stop happened to need.
#pragma once

#include <cstddef>

namespace amm {

struct RansacDef {
  // --- scoring ---
  // A local landmark is an inlier of a hypothesis when a map landmark lies within this
  // distance (m, at least 1 mm) of its image. Large enough for landmark estimates good
  // to a few cm (5 cm Gaussian noise: 99% inside), small enough to tell places apart on
  // a pole-lined road (2 poles/m): a wrong placement still hits a pole by chance with
  // probability 1 - exp(-2 r x 2/m), 55% at 0.2 m but 70% at 0.3 m, where aliases
  // began to outscore the truth.
  double inlier_radius = 0.2;

  // --- pair table (built once per map) ---
  // Pairs longer than this (m) are neither tabled nor sampled: two landmarks seen from
  // one place are at most 2 x ORF range (10 m) apart.
  double max_pair_length = 20.0;
  // Shorter pairs fix the rotation too poorly to be worth a sample (m).
  double min_pair_length = 1.0;
  // A local pair meets the map pairs whose length agrees within this (m). Must not
  // exceed inlier_radius, so the two sampled landmarks are always inliers of their own
  // hypothesis. 0.2 m is ~3 sigma of a pair length with 5 cm landmark noise.
  double pair_tolerance = 0.2;
  // Construction fails (LocalizeError) when the map has more pairs than this (a very
  // dense map: lower max_pair_length). 20 M pairs take 240 MB.
  std::size_t max_pairs = 20'000'000;

  // --- sampling (RANSAC only; the exhaustive matcher tries every local pair) ---
  // An iteration samples one local pair (without replacement) and tries it against
  // every map pair of matching length, in both orientations.
  int max_iterations = 100;
  // Adaptive stop: after an iteration, stop when the best hypothesis explains at least
  // stop_score of the local landmarks and the iterations done reach the standard bound
  // log(1 - confidence) / log(1 - w^2), w = that best fraction.
  double stop_score = 0.5;
  double confidence = 0.99;

  // --- refinement ---
  // Least-squares (2D Procrustes, no scale) passes on the inliers of each kept
  // hypothesis; a pass is kept only if it gains inliers or lowers their RMS; 0 = off.
  int refine_iterations = 3;

  // --- ranked output ---
  // Distinct hypotheses kept (and returned), best first.
  int max_hypotheses = 16;
  // Hypotheses scoring below this fraction are dropped.
  double min_score = 0.0;
  // Only contenders are kept: hypotheses scoring at least relative_score of the best
  // one, or at most score_slack landmarks fewer (so small local maps keep their
  // near-ties: 4 of 5 against 5 of 5). Besides trimming the list to real alternatives,
  // this is what makes scoring fast: a hypothesis is dropped as soon as it has missed
  // more landmarks than a contender may. relative_score = 0 keeps the best
  // max_hypotheses whatever their score.
  double relative_score = 0.9;
  int score_slack = 2;
  // Two hypotheses are the same when they place the local landmarks' centroid within
  // merge_distance (m) of each other and differ in heading by at most merge_angle_deg;
  // the better one is kept. Compared at the centroid (not at the local frame's origin,
  // which may lie far away from the landmarks) so the test means "the local map lands
  // in the same place".
  double merge_distance = 0.5;
  double merge_angle_deg = 5.0;
};

// Throws LocalizeError naming the first out-of-range field.
void validate(const RansacDef& def);

}  // namespace amm
