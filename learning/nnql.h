// Nearest-neighbour Q-learning (NNQL): one exact radius-search memory per
// action; Q(s, a) is the mean q of the items of engine a within rho of s (Q0 when there
// is none).
//
// Promise: a training step on (s, a, r, s') sets y = r + gamma * max over the actions
// executable at s' of Q(s', a') (y = r after the episode's last step), moves every
// neighbour of s in engine a by alpha * (y - q), and inserts s with q = y when engine a
// has no item within rho_insert of s. Neighbours are visited in id order, so training
// is a pure function of its inputs. States are the RRF of the LMD under a place
// recognizer (L1 radius, exact units), or the raw 64-bit code (Hamming radius).
// Greedy ties are broken by the episode's Rng.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "episode/planner.h"
#include "learning/action_memory.h"
#include "learning/neighbour_cache.h"
#include "vpr/place_recognizer.h"
#include "vpr/rrf.h"

namespace amm {

// What a greedy (test) planner takes as Q(s, a) when engine a has no item within rho of
// s (docs/DESIGN.md, "NNQL"): q0 (the paper's rule), or the mean q of every item of
// engine a (the action's value regardless of state: a back-off to the marginal), or
// known_first: an action without neighbours is chosen only when no executable action has
// any (then by the action mean), so a value measured near s is never weighed against one
// averaged over all states.
enum class NnqlUnseen : std::uint32_t { Q0 = 0, ActionMean = 1, KnownFirst = 2 };
const char* nnql_unseen_name(NnqlUnseen u);  // "q0", "action_mean", "known_first"

// The target a training step moves Q(s, a) toward (docs/DESIGN.md, "NNQL"): `td`, the
// paper's one-step target r + gamma * max Q(s', a'), applied at the next decision; or
// `monte_carlo`, the discounted return the episode actually collected from s on,
// applied to every step in order when the episode ends (no bootstrap from Q); or
// `n_step`, the n = n_steps-step return r_t + gamma r_t+1 + ... + gamma^(n-1) r_t+n-1 +
// gamma^n max Q(s_t+n, a'), applied at the decision in s_t+n, and the steps left when
// the episode ends get their return without a bootstrap (n = 1 is `td`; n at least the
// episode's steps is `monte_carlo`, update for update).
enum class NnqlTarget : std::uint32_t { Td = 0, MonteCarlo = 1, NStep = 2 };
const char* nnql_target_name(NnqlTarget t);  // "td", "monte_carlo", "n_step"

// What a training step's reward counts (docs/DESIGN.md, "Rewards"): `detected`, the
// paper's, the poles detected for the first time; `localization`, 1 when the step is
// localized (the test metric's rule: docs/DESIGN.md, "Localization and metrics") and 0
// otherwise; `mixed`, the new poles plus localization_weight times that 1 or 0. Training
// only: not stored in model files; anything but `detected` runs the localizer at every
// training step (experiment/training_reward.h).
enum class NnqlReward : std::uint32_t { Detected = 0, Localization = 1, Mixed = 2 };
const char* nnql_reward_name(NnqlReward r);  // "detected", "localization", "mixed"

// What NNQL's state shows of new ground besides the place (docs/DESIGN.md, "NNQL: a
// state that shows new ground"; learning/ground_feature.h): `none`, the paper's state;
// `ahead`, 3 values from the agent's own local map: unknown ground within ground_range
// straight ahead (0), else the nearest unknown ground straight ahead is no farther than
// straight behind (1), or it is farther (2); `ahead_behind`, 9 values: the distances
// straight ahead and straight behind each binned at ground_range and 3 ground_range. The
// feature splits each action's memory: Q(s, a) averages only the items of a stored with
// the same value. `axis`: as `ahead`, along the action frame's +x axis and against it
// (the ICS axis with its sign: the direction the actions' +x moves take) instead of the
// heading.
enum class NnqlGround : std::uint32_t { None = 0, Ahead = 1, AheadBehind = 2, Axis = 3 };
const char* nnql_ground_name(NnqlGround g);  // "none", "ahead", "ahead_behind", "axis"
int ground_values(NnqlGround g);             // 1, 3, 9, 3

struct NnqlDef {
  double alpha = 0.1;
  double gamma = 0.9;
  double rho = 2.0;                    // neighbour radius: L1 on RRFs, Hamming bits on codes
  double rho_insert = 0.0;             // insert when no item is this close (0: an exact duplicate)
  double q0 = 0.0;                     // Q of an action with no neighbour (training; test with unseen = q0)
  NnqlUnseen unseen = NnqlUnseen::Q0;  // test time only: not stored in model files
  // Exploration: epsilon = 1 / (epsilon_slope * (episode + 1) + epsilon_offset).
  double epsilon_slope = 0.1;
  double epsilon_offset = 1.0;
  int epochs = 1;                            // passes over the training environments
  NnqlTarget target = NnqlTarget::Td;        // training only: not stored in model files
  int n_steps = 1;                           // target = n_step: n (training only)
  NnqlReward reward = NnqlReward::Detected;  // training only: not stored in model files
  double localization_weight = 1.0;          // reward = mixed: the weight of a localized step
  NnqlGround ground = NnqlGround::None;      // stored in model files (format version 2)
  double ground_range = 20.0;                // m, ground != none
  bool fast_index = true;                    // multi-index hash / inverted lists (false: brute force)
  // What the planner relies on: alpha, gamma in [0, 1]; radii in [0, 64]; q0 finite;
  // epsilon_slope >= 0 and epsilon_offset > 0 (epsilon's divisor is never 0); epochs >= 1;
  // target a target; n_steps in [1, 1000]; reward a reward; localization_weight in [0, 1e6]; ground a ground
  // feature and ground_range in [1, 1000].
  void validate() const;
};

class NnqlPlanner final : public Planner {
 public:
  // `recognizer` is required for StateKind::Rrf (and must outlive the planner).
  NnqlPlanner(std::string name, const NnqlDef& def, StateKind kind, int actions, const PlaceRecognizer* recognizer,
              const RrfDef& rrf = {});
  // A greedy planner sharing this one's memory (read only): one per test thread. Its
  // rule for actions without neighbours is `unseen` (the model's def may predate it).
  std::unique_ptr<NnqlPlanner> test_copy(NnqlUnseen unseen = NnqlUnseen::Q0) const;

  std::string name() const override { return name_; }
  // Training: epsilon-greedy with the schedule at `episode`, TD updates on. Test: greedy.
  void set_training(bool training, int episode = 0);
  double epsilon() const { return epsilon_; }

  void begin_episode() override;
  int choose(const PlanContext& ctx, Rng& rng) override;
  void observe(int action, double reward) override;
  void end_episode() override;
  // Per executable action: value = q_value(s, a) and support = neighbour_count(s, a),
  // s the context's state (read only: what choose() weighs, without choosing).
  bool explain(const PlanContext& ctx, std::vector<ActionScore>& out) override;

  // Q(s, a) for a state; *seen (when given) says whether engine a has a neighbour of s.
  double q_value(const NnqlState& s, int action, bool* seen = nullptr) const;
  // The items of engine a within rho of s: the ones Q(s, a) averages.
  int neighbour_count(const NnqlState& s, int action) const;
  NnqlState state_of(std::uint64_t code) const;
  // The state of a decision: state_of(ctx.code) and, with a ground feature, its value
  // from ctx.perception (which must then be set).
  NnqlState state_of(const PlanContext& ctx) const;
  int actions() const { return actions_; }
  // The memory engine of (s, action): action + actions() * s.ground.
  int engine(int action, const NnqlState& s) const { return action + actions_ * s.ground; }

  QMemory& memory() { return *memory_; }
  const QMemory& memory() const { return *memory_; }
  const NnqlDef& def() const { return def_; }
  const RrfDef& rrf_def() const { return rrf_def_; }
  StateKind kind() const { return kind_; }
  long updates() const { return updates_; }
  // The neighbour-list cache (on by default; results never depend on it).
  void set_neighbour_cache(const NeighbourCacheDef& def) { neighbours_ = NeighbourCache(kind_, def_.rho, def); }
  const NeighbourCache& neighbour_cache() const { return neighbours_; }

 private:
  void update(const NnqlState& s, int action, double target);

  std::string name_;
  NnqlDef def_;
  StateKind kind_;
  int actions_;
  const PlaceRecognizer* recognizer_;
  RrfDef rrf_def_;
  std::shared_ptr<QMemory> memory_;
  bool training_ = false;
  double epsilon_ = 0;
  // The pending transition (s, a, r) waiting for s'.
  bool pending_ = false;
  NnqlState s_;
  int a_ = -1;
  double r_ = 0;
  long updates_ = 0;
  mutable NeighbourCache neighbours_;  // radius rho; exact (learning/neighbour_cache.h)
  std::vector<std::int32_t> top_;
  std::vector<double> action_mean_;  // per engine, for unseen = action_mean (test copies)
  // target = monte_carlo: the episode's steps so far, updated when it ends; n_step: the
  // steps whose n-step return is not complete yet (at most n_steps).
  struct Step {
    NnqlState s;
    int action;
    double reward;  // at the episode's end: the return from this step on
  };
  std::vector<Step> episode_;
};

}  // namespace amm
