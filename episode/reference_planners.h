// Reference policies (docs/DESIGN.md, "Reference policies"): hand-written planners that
// bound what a learned planner can reach with the same action set. They are methods of
// the experiment (drawn dashed, listed apart), never counted as the paper's methods.
//
// Promise: all are deterministic given the context and the Rng; ForwardPlanner,
// FrontierPlanner and LookaheadOraclePlanner never draw from the Rng;
// GreedyOraclePlanner draws one number only when several actions tie for the most new
// poles. FrontierPlanner reads only the agent's own perception (its local map, free
// space and ICS) and the action set, never the context's ground-truth fields; the
// oracles read the true map.
#pragma once

#include <cstdint>
#include <optional>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "episode/executability.h"
#include "episode/planner.h"
#include "perception/known_ground.h"
#include "perception/local_map.h"
#include "sim/range_finder.h"

namespace amm {

// The reference policies' settings (scenario section `reference`).
struct ReferenceDef {
  int horizon = 3;  // lookahead_oracle: steps searched ahead
  // Throws InputError unless horizon is in [1, kMaxHorizon].
  void validate() const;
  static constexpr int kMaxHorizon = 5;  // the search is exhaustive: ~actions^horizon leaves
};

// Moves `forward` (default +20 m along the action frame's x-axis: with the ICS, "along
// the structure, the way the robot faces") when that action is executable; otherwise
// the executable action whose translation is closest (Euclidean) to it, the smallest
// action index among equals.
class ForwardPlanner final : public Planner {
 public:
  explicit ForwardPlanner(Vec2 forward = {20.0, 0.0}) : forward_(forward) {}
  std::string name() const override { return "forward"; }
  int choose(const PlanContext& ctx, Rng& rng) override;

 private:
  Vec2 forward_;
};

// Looks ahead with the true map: the executable action whose noise-free scan at its
// destination hits the most poles not detected yet; ties uniformly by the Rng.
// explain(): per executable action, value = that count (support -1).
class GreedyOraclePlanner final : public Planner {
 public:
  std::string name() const override { return "greedy_oracle"; }
  int choose(const PlanContext& ctx, Rng& rng) override;
  bool explain(const PlanContext& ctx, std::vector<ActionScore>& out) override;

 private:
  void count_fresh(const PlanContext& ctx);  // fresh_[a]: new poles at a's destination (-1: not executable)
  Scan scan_;
  std::vector<int> fresh_;
  std::vector<int> best_;
  std::vector<std::uint8_t> counted_;
};

// Frontier exploration (Yamauchi 1997) on the agent's own local map (docs/DESIGN.md,
// "Reference policies"). The local map's free space is read on a lattice of `cell`-metre
// cells in the local-map frame (perception/known_ground.h): a cell is known when one of a
// 3 x 3 lattice of points in it is swept free space or a landmark lies in it, else
// unknown; a frontier cell is a known free cell with an unknown 4-neighbour. Each executable action's destination is
// taken in the robot's own frame (ActionSet::destination from Perception::robot() in
// Perception::frame()); its gain is the unknown area (cells x cell^2) within the ORF
// range of it, and it reaches a frontier when a frontier cell lies within that range.
// Among the actions that reach a frontier it takes the largest gain per metre moved
// (gain / |translation|); when none does, the action whose destination is nearest the
// frontier cell nearest the robot (searched out to `search_radius`); with no frontier
// there either, the smallest executable index. Ties: the smallest action index.
// explain(): value = gain per metre, support = unknown cells (frontier-reaching actions
// only; the others value -1).
class FrontierPlanner final : public Planner {
 public:
  explicit FrontierPlanner(double cell = 1.0, double search_radius = 200.0);
  std::string name() const override { return "frontier"; }
  int choose(const PlanContext& ctx, Rng& rng) override;
  bool explain(const PlanContext& ctx, std::vector<ActionScore>& out) override;

 private:
  void score(const PlanContext& ctx);  // gain_, reaches_, dest_ of every action
  double cell_, search_radius_;
  std::optional<KnownGround> ground_;  // the cell states, for one decision
  std::vector<int> gain_;              // unknown cells within range of each destination (-1: not executable)
  std::vector<std::uint8_t> reaches_;
  std::vector<Vec2> dest_;
};

// Looks `horizon` steps ahead with the true map: for each executable action a, the most
// new poles (noise-free scans, each pole counted once) any sequence of `horizon` moves
// starting with a detects, where every later move must be executable by the episode's
// own rule (mark_executable) given the poles that sequence detected, from the true
// destinations, with the action frame kept as it is now (the look-ahead does not
// re-estimate the ICS; a step with nothing executable ends the sequence). The search is
// exhaustive (branch and bound: a move is skipped only when its new poles plus the
// undetected poles within (steps left - 1) x reach + range of its destination cannot
// beat the best sequence found from the same node; scans and collision checks are
// memoised per destination pose, exactly, within an episode). It takes the largest total; ties by
// the most new poles at the first move, then ForwardPlanner's rule among the tied.
// explain(): value = the total for each action, support = new poles at its first move.
class LookaheadOraclePlanner final : public Planner {
 public:
  explicit LookaheadOraclePlanner(int horizon = ReferenceDef{}.horizon);
  std::string name() const override { return "lookahead_oracle"; }
  void begin_episode() override;
  int choose(const PlanContext& ctx, Rng& rng) override;
  bool explain(const PlanContext& ctx, std::vector<ActionScore>& out) override;
  int horizon() const { return horizon_; }

 private:
  // A pose (or a position, theta 0) by the bits of its doubles: the memos are exact.
  struct PoseKey {
    std::uint64_t bits[3];
    bool operator==(const PoseKey&) const = default;
  };
  struct PoseKeyHash {
    std::size_t operator()(const PoseKey& k) const;
  };
  static PoseKey key_of(double x, double y, double theta);
  struct Level {  // one depth of the search
    std::vector<std::uint8_t> executable;
    std::vector<Pose2> destinations;
    std::vector<int> order;
    std::vector<int> fresh;
  };
  void prepare(const PlanContext& ctx);
  const std::vector<std::int32_t>& poles_seen(const Pose2& pose);  // memoised cast
  bool is_free(Vec2 p);                                            // memoised World::is_free
  int fresh(const std::vector<std::int32_t>& poles) const;         // of them, not detected yet
  int mark(const std::vector<std::int32_t>& poles);                // marks them detected; returns how many were new
  void unmark(int n);                                              // undoes the latest n marks
  int bound(Vec2 p, int steps_left);                               // undetected poles steps_left moves can reach
  int search(const Pose2& pose, int steps_left, int depth);
  // root_value_ and root_fresh_ of every action (-1: not executable; without `exact`,
  // also an action whose total cannot tie the best).
  void evaluate(const PlanContext& ctx, bool exact);

  int horizon_;
  ForwardPlanner forward_;
  const PlanContext* ctx_ = nullptr;
  double range_ = 0;
  int last_step_ = 0;
  const World* world_ = nullptr;
  // Per destination pose: the distinct poles of its noise-free scan, sorted.
  std::unordered_map<PoseKey, std::vector<std::int32_t>, PoseKeyHash> memo_;
  std::unordered_map<PoseKey, bool, PoseKeyHash> free_memo_;  // per position
  Scan scan_;
  std::vector<std::uint8_t> detected_;  // the real detections plus the sequence's
  std::vector<std::int32_t> marked_;    // the sequence's, in marking order
  std::vector<Level> levels_;
  std::vector<int> near_;
  ExecutabilityScratch scratch_;
  std::vector<int> root_value_, root_fresh_;
  std::vector<std::uint8_t> tied_;
};

}  // namespace amm
