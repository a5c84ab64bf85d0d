// Shared episode settings of the tests.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "episode/episode.h"
#include "episode/planner.h"
#include "perception/ics.h"
#include "tests/support/scenes.h"

namespace amm::test {

// Feeds every step of one episode to two observers, in order.
class TwoObservers final : public EpisodeObserver {
 public:
  TwoObservers(EpisodeObserver& a, EpisodeObserver& b) : a_(a), b_(b) {}
  void on_step(int t, const World& w, const Scan& s, const Perception& p, const EpisodeStep& e) override {
    a_.on_step(t, w, s, p, e);
    b_.on_step(t, w, s, p, e);
  }

 private:
  EpisodeObserver& a_;
  EpisodeObserver& b_;
};

// A planner that hands every choice it makes, with its context, to a rule (the rule
// checks it against a reference) and counts the decisions.
class Checked final : public Planner {
 public:
  using Rule = std::function<void(const PlanContext&, int)>;
  Checked(Planner& inner, Rule rule) : inner_(inner), rule_(std::move(rule)) {}
  std::string name() const override { return inner_.name(); }
  int choose(const PlanContext& ctx, Rng& rng) override {
    const int a = inner_.choose(ctx, rng);
    rule_(ctx, a);
    ++decisions;
    return a;
  }
  int decisions = 0;

 private:
  Planner& inner_;
  Rule rule_;
};

// The default episode setup with `steps` steps and the ICS in `mode`.
inline EpisodeSetup episode_setup(int steps, IcsMode mode) {
  EpisodeSetup setup;
  setup.episode.steps = steps;
  setup.perception.ics.mode = mode;
  return setup;
}

struct LayoutCase {
  LayoutType type;
  IcsMode mode;
  PoleMap map;
  EpisodeSetup setup;
};

// Every generated layout type (its prototype drawn from Rng(seed)) with the ICS modes
// none and axis+origin, each with episode_setup(steps, mode).
inline std::vector<LayoutCase> layout_cases(std::uint64_t seed, int steps) {
  std::vector<LayoutCase> out;
  for (LayoutType t : kGeneratedLayouts) {
    for (IcsMode mode : {IcsMode::None, IcsMode::AxisOrigin}) {
      out.push_back({t, mode, prototype_map(t, seed), episode_setup(steps, mode)});
    }
  }
  return out;
}

}  // namespace amm::test
