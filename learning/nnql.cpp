#include "learning/nnql.h"

#include <cmath>
#include <limits>

#include "core/def_check.h"
#include "learning/ground_feature.h"

namespace amm {

void NnqlDef::validate() const {
  check_closed(alpha, 0, 1, "nnql.alpha");
  check_closed(gamma, 0, 1, "nnql.gamma");
  check_closed(rho, 0, 64, "nnql.rho");
  check_closed(rho_insert, 0, 64, "nnql.rho_insert");
  check_closed(q0, -1e9, 1e9, "nnql.q0");
  check_at_least(epsilon_slope, 0, "nnql.epsilon_slope");
  check_positive(epsilon_offset, "nnql.epsilon_offset");
  check_closed(epochs, 1, 1e9, "nnql.epochs");
  if (target != NnqlTarget::Td && target != NnqlTarget::MonteCarlo && target != NnqlTarget::NStep)
    fail_def("nnql.target", "is not a target");
  check_closed(n_steps, 1, 1000, "nnql.n_steps");
  if (reward != NnqlReward::Detected && reward != NnqlReward::Localization && reward != NnqlReward::Mixed)
    fail_def("nnql.reward", "is not a reward");
  check_closed(localization_weight, 0, 1e6, "nnql.localization_weight");
  if (ground != NnqlGround::None && ground != NnqlGround::Ahead && ground != NnqlGround::AheadBehind &&
      ground != NnqlGround::Axis)
    fail_def("nnql.ground", "is not a ground feature");
  check_closed(ground_range, 1, 1000, "nnql.ground_range");
}

const char* nnql_ground_name(NnqlGround g) {
  switch (g) {
    case NnqlGround::Ahead: return "ahead";
    case NnqlGround::AheadBehind: return "ahead_behind";
    case NnqlGround::Axis: return "axis";
    default: return "none";
  }
}

int ground_values(NnqlGround g) {
  switch (g) {
    case NnqlGround::Ahead:
    case NnqlGround::Axis: return 3;
    case NnqlGround::AheadBehind: return 9;
    default: return 1;
  }
}

const char* nnql_reward_name(NnqlReward r) {
  switch (r) {
    case NnqlReward::Localization: return "localization";
    case NnqlReward::Mixed: return "mixed";
    default: return "detected";
  }
}

const char* nnql_target_name(NnqlTarget t) {
  switch (t) {
    case NnqlTarget::MonteCarlo: return "monte_carlo";
    case NnqlTarget::NStep: return "n_step";
    default: return "td";
  }
}

NnqlPlanner::NnqlPlanner(std::string name, const NnqlDef& def, StateKind kind, int actions,
                         const PlaceRecognizer* recognizer, const RrfDef& rrf)
    : name_(std::move(name)),
      def_(validated(def)),
      kind_(kind),
      actions_(actions),
      recognizer_(recognizer),
      rrf_def_(rrf),
      memory_(std::make_shared<QMemory>(kind, actions * ground_values(def_.ground), def.fast_index)),
      neighbours_(kind, def.rho) {
  if (kind == StateKind::Rrf && !recognizer_)
    throw std::invalid_argument("NNQL on RRF states needs a place recognizer");
  if (actions < 1) throw std::invalid_argument("NNQL needs at least one action");
}

const char* nnql_unseen_name(NnqlUnseen u) {
  switch (u) {
    case NnqlUnseen::Q0: return "q0";
    case NnqlUnseen::ActionMean: return "action_mean";
    case NnqlUnseen::KnownFirst: return "known_first";
  }
  return "?";
}

std::unique_ptr<NnqlPlanner> NnqlPlanner::test_copy(NnqlUnseen unseen) const {
  auto copy = std::make_unique<NnqlPlanner>(*this);
  copy->set_training(false);
  copy->pending_ = false;
  copy->def_.unseen = unseen;
  copy->action_mean_.clear();
  if (unseen == NnqlUnseen::ActionMean || unseen == NnqlUnseen::KnownFirst) {
    for (int a = 0; a < memory_->actions(); ++a) {
      const std::vector<double>& q = memory_->action(a).q;
      double sum = 0;
      for (double v : q) sum += v;  // in id order: deterministic
      copy->action_mean_.push_back(q.empty() ? def_.q0 : sum / static_cast<double>(q.size()));
    }
  }
  return copy;
}

void NnqlPlanner::set_training(bool training, int episode) {
  // Training's neighbour lists are not needed after it (a trained model is kept for the
  // whole test stage; its test copies start their own caches).
  if (training_ && !training) neighbours_.clear();
  training_ = training;
  epsilon_ = training ? 1.0 / (def_.epsilon_slope * (episode + 1) + def_.epsilon_offset) : 0.0;
}

NnqlState NnqlPlanner::state_of(std::uint64_t code) const {
  NnqlState s;
  s.code = code;
  if (kind_ == StateKind::Rrf) s.rrf = make_rrf(*recognizer_, code, rrf_def_);
  return s;
}

NnqlState NnqlPlanner::state_of(const PlanContext& ctx) const {
  NnqlState s = state_of(ctx.code);
  if (def_.ground != NnqlGround::None) {
    if (!ctx.perception) throw std::logic_error("NNQL's ground feature needs the context's perception");
    s.ground = ground_feature(def_, *ctx.perception);
  }
  return s;
}

double NnqlPlanner::q_value(const NnqlState& s, int action, bool* seen) const {
  const int e = engine(action, s);
  const ActionMemory& m = memory_->action(e);
  const std::vector<std::int32_t>& ids = neighbours_.neighbours(m, e, s);
  if (seen) *seen = !ids.empty();
  if (ids.empty()) {
    if (!training_ && def_.unseen != NnqlUnseen::Q0 && !action_mean_.empty()) {
      return action_mean_[static_cast<std::size_t>(e)];
    }
    return def_.q0;
  }
  double sum = 0;
  for (const std::int32_t id : ids) sum += m.q[static_cast<std::size_t>(id)];
  return sum / static_cast<double>(ids.size());
}

void NnqlPlanner::begin_episode() {
  pending_ = false;
  episode_.clear();
}

void NnqlPlanner::update(const NnqlState& s, int action, double target) {
  const int e = engine(action, s);
  ActionMemory& m = memory_->action(e);
  const std::vector<std::int32_t>& ids = neighbours_.neighbours(m, e, s);
  for (const std::int32_t id : ids) {
    double& q = m.q[static_cast<std::size_t>(id)];
    q += def_.alpha * (target - q);
  }
  // Insert unless an item lies within rho_insert: the rho list holds every such item.
  bool close = false;
  if (def_.rho_insert >= def_.rho) {
    close = !ids.empty();
  } else if (def_.rho_insert == 0.0) {  // distance 0 is identity: a hash lookup
    close = m.contains(s);
  } else {
    for (const std::int32_t id : ids) {
      if (m.within(s, id, def_.rho_insert)) {
        close = true;
        break;
      }
    }
  }
  if (!close) m.insert(s, target);
  ++updates_;
}

int NnqlPlanner::neighbour_count(const NnqlState& s, int action) const {
  const int e = engine(action, s);
  return static_cast<int>(neighbours_.neighbours(memory_->action(e), e, s).size());
}

bool NnqlPlanner::explain(const PlanContext& ctx, std::vector<ActionScore>& out) {
  const NnqlState s = state_of(ctx);
  out.clear();
  const auto& exec = *ctx.executable;
  for (std::size_t a = 0; a < exec.size(); ++a) {
    if (!exec[a]) continue;
    const int action = static_cast<int>(a);
    out.push_back({action, q_value(s, action), neighbour_count(s, action)});
  }
  return true;
}

int NnqlPlanner::choose(const PlanContext& ctx, Rng& rng) {
  const NnqlState s = state_of(ctx);
  const auto& exec = *ctx.executable;
  // Q of every executable action: for the TD target of the pending step and the choice.
  double best = -std::numeric_limits<double>::infinity();
  top_.clear();
  // known_first (test only): once an executable action has neighbours, actions without
  // any are out of the running.
  const bool known_first = !training_ && def_.unseen == NnqlUnseen::KnownFirst;
  bool any_seen = false;
  for (std::size_t a = 0; a < exec.size(); ++a) {
    if (!exec[a]) continue;
    bool seen = false;
    const double q = q_value(s, static_cast<int>(a), &seen);
    if (known_first && seen != any_seen) {
      if (!seen) continue;
      any_seen = true;  // the first action with neighbours: start again among those
      best = -std::numeric_limits<double>::infinity();
      top_.clear();
    }
    if (q > best) {
      best = q;
      top_.assign(1, static_cast<std::int32_t>(a));
    } else if (q == best) {
      top_.push_back(static_cast<std::int32_t>(a));
    }
  }
  if (training_ && pending_) {  // td only (see observe)
    update(s_, a_, r_ + def_.gamma * best);
    pending_ = false;
  }
  if (training_ && def_.target == NnqlTarget::NStep && episode_.size() == static_cast<std::size_t>(def_.n_steps)) {
    // The oldest step's n-step return is complete: its n rewards, then gamma^n max Q(s').
    double g = best;
    for (auto it = episode_.rbegin(); it != episode_.rend(); ++it) g = it->reward + def_.gamma * g;
    update(episode_.front().s, episode_.front().action, g);
    episode_.erase(episode_.begin());
  }

  int chosen;
  if (training_ && rng.bernoulli(epsilon_)) {
    std::uint64_t pick = rng.below(static_cast<std::uint64_t>(ctx.executable_count));
    chosen = -1;
    for (std::size_t a = 0; a < exec.size(); ++a) {
      if (exec[a] && pick-- == 0) {
        chosen = static_cast<int>(a);
        break;
      }
    }
  } else {
    chosen = top_[top_.size() == 1 ? 0 : rng.below(top_.size())];
  }
  if (training_) {
    s_ = s;
    a_ = chosen;
  }
  return chosen;
}

void NnqlPlanner::observe(int action, double reward) {
  if (!training_ || action != a_) return;
  if (def_.target != NnqlTarget::Td) {
    episode_.push_back({s_, a_, reward});  // its target is known n steps on, or at the end
    return;
  }
  r_ = reward;
  pending_ = true;
}

void NnqlPlanner::end_episode() {
  if (!training_) return;
  if (pending_) {
    update(s_, a_, r_);
    pending_ = false;
  }
  // Monte Carlo (and the steps an n-step return did not complete): each step's reward
  // becomes its return G_t = r_t + gamma * G_{t+1}, then the steps are updated in order.
  double g = 0;
  for (auto it = episode_.rbegin(); it != episode_.rend(); ++it) it->reward = g = it->reward + def_.gamma * g;
  for (const Step& step : episode_) update(step.s, step.action, step.reward);
  episode_.clear();
}

}  // namespace amm
