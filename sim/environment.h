// Domain shift and the environment sets.
//
// Promise: an environment is a pure function of (prototype, def, seed, its index):
// training environment k = prototype + `train_changes` operations from stream
// ("train-env", k); test environment k = training environment `source` (drawn from
// stream ("test-env", k)) + M operations, M = round(test_change_fraction * |source|).
// Environments are generated on demand; nothing holds 1,000 Box2D worlds.
#pragma once

#include <cstdint>
#include <vector>

#include "core/rng.h"
#include "sim/layout.h"

namespace amm {

struct DomainShiftDef {
  int train_environments = 1000;
  int test_environments = 100;
  // Operations per training environment, as a fraction of the prototype's poles.
  double train_change_fraction = 0.1;
  // Operations per test environment, as a fraction of its source's poles.
  double test_change_fraction = 0.1;
  // Probability that an operation is an appearance (else a removal).
  double appearance_probability = 0.5;
  // Throws InputError unless both environment counts are at least 1, both fractions at
  // least 0 and the probability in [0, 1] (EnvironmentSet calls it).
  void validate() const;
};

struct Environment {
  PoleMap map;
  int source = -1;  // for a test environment: the training environment it came from
};

// Applies `ops` appearance/removal operations. Appearances are uniform in `region`;
// a removal erases a uniformly chosen pole (keeping the order of the others); a removal
// on an empty map becomes an appearance.
void apply_domain_shift(PoleMap& map, int ops, const Box& region, double appearance_probability, Rng& rng);

class EnvironmentSet {
 public:
  // `appearance_margin`: how far outside the prototype's bounding box new poles may
  // appear.
  EnvironmentSet(PoleMap prototype, DomainShiftDef def, std::uint64_t seed, double appearance_margin);

  const PoleMap& prototype() const { return prototype_; }
  const DomainShiftDef& def() const { return def_; }
  Box appearance_region() const { return region_; }

  Environment train(int k) const;
  Environment test(int k) const;
  int test_source(int k) const;

 private:
  PoleMap prototype_;
  DomainShiftDef def_;
  std::uint64_t seed_;
  Box region_;
};

}  // namespace amm
