#include "sim/environment.h"

#include <algorithm>
#include <cmath>

#include "core/def_check.h"
#include "sim/layout.h"

namespace amm {

void apply_domain_shift(PoleMap& map, int ops, const Box& region, double appearance_probability, Rng& rng) {
  for (int i = 0; i < ops; ++i) {
    const bool appear = rng.bernoulli(appearance_probability) || map.empty();
    if (appear) {
      const double x = rng.uniform(region.lo.x, region.hi.x);
      const double y = rng.uniform(region.lo.y, region.hi.y);
      map.poles.push_back({static_cast<float>(x), static_cast<float>(y)});
    } else {
      map.poles.erase(map.poles.begin() + static_cast<std::ptrdiff_t>(rng.below(map.size())));
    }
  }
}

void DomainShiftDef::validate() const {
  check_at_least(train_environments, 1, "domain_shift.train_environments");
  check_at_least(test_environments, 1, "domain_shift.test_environments");
  check_at_least(train_change_fraction, 0, "domain_shift.train_change_fraction");
  check_at_least(test_change_fraction, 0, "domain_shift.test_change_fraction");
  check_closed(appearance_probability, 0, 1, "domain_shift.appearance_probability");
}

namespace {

// Appearing poles stay within the coordinate limit every layout keeps (sim/layout.h).
Box clipped_region(const PoleMap& prototype, double margin) {
  Box b = prototype.bounds().grown(margin);
  const double m = kMaxPoleCoordinate;
  b.lo = {std::clamp(b.lo.x, -m, m), std::clamp(b.lo.y, -m, m)};
  b.hi = {std::clamp(b.hi.x, -m, m), std::clamp(b.hi.y, -m, m)};
  return b;
}

}  // namespace

EnvironmentSet::EnvironmentSet(PoleMap prototype, DomainShiftDef def, std::uint64_t seed, double appearance_margin)
    : prototype_(std::move(prototype)),
      def_(validated(def)),
      seed_(seed),
      region_(clipped_region(prototype_, appearance_margin)) {}

Environment EnvironmentSet::train(int k) const {
  Rng rng = Rng::stream(seed_, "train-env", static_cast<std::uint64_t>(k));
  Environment env{prototype_, -1};
  const int ops = static_cast<int>(std::lround(def_.train_change_fraction * static_cast<double>(prototype_.size())));
  apply_domain_shift(env.map, ops, region_, def_.appearance_probability, rng);
  env.map.poles.shrink_to_fit();
  return env;
}

int EnvironmentSet::test_source(int k) const {
  Rng rng = Rng::stream(seed_, "test-env-source", static_cast<std::uint64_t>(k));
  return static_cast<int>(rng.below(static_cast<std::uint64_t>(def_.train_environments)));
}

Environment EnvironmentSet::test(int k) const {
  const int source = test_source(k);
  Environment env = train(source);
  env.source = source;
  Rng rng = Rng::stream(seed_, "test-env", static_cast<std::uint64_t>(k));
  const int ops = static_cast<int>(std::lround(def_.test_change_fraction * static_cast<double>(env.map.size())));
  apply_domain_shift(env.map, ops, region_, def_.appearance_probability, rng);
  env.map.poles.shrink_to_fit();
  return env;
}

}  // namespace amm
