#include "config/method.h"

#include <stdexcept>

#include "config/scenario.h"
#include "core/error.h"
#include "episode/action_set.h"
#include "episode/reference_planners.h"

namespace amm {

const std::vector<MethodSpec>& method_specs() {
  static const std::vector<MethodSpec> specs{
      {"random", "RANDOM", false, StateKind::Rrf, IcsMode::None, PlannerKind::Random, false},
      {"lmd_rrt_none", "LMD+RRT w/o adjust", true, StateKind::Rrf, IcsMode::None, PlannerKind::Nnql, false},
      {"lmd_rrt_axis", "LMD+RRT w/ adjust axis", true, StateKind::Rrf, IcsMode::Axis, PlannerKind::Nnql, false},
      {"lmd_rrt_axis_origin", "LMD+RRT w/ adjust axis+origin", true, StateKind::Rrf, IcsMode::AxisOrigin,
       PlannerKind::Nnql, false},
      {"lmd_code", "LMD code (no VPR)", true, StateKind::Code, IcsMode::AxisOrigin, PlannerKind::Nnql, false},
      // Reference policies share the proposed method's action frame (the ICS with axis
      // and origin), so they bound what a planner with its action set can reach.
      {"forward", "FORWARD (reference)", false, StateKind::Rrf, IcsMode::AxisOrigin, PlannerKind::Forward, true},
      {"greedy_oracle", "GREEDY ORACLE (reference)", false, StateKind::Rrf, IcsMode::AxisOrigin,
       PlannerKind::GreedyOracle, true},
      {"frontier", "FRONTIER (reference)", false, StateKind::Rrf, IcsMode::AxisOrigin, PlannerKind::Frontier, true},
      {"lookahead_oracle", "LOOK-AHEAD ORACLE (reference)", false, StateKind::Rrf, IcsMode::AxisOrigin,
       PlannerKind::LookaheadOracle, true},
  };
  return specs;
}

namespace {
std::vector<std::string> names_of(bool learned_only) {
  std::vector<std::string> v;
  for (const MethodSpec& m : method_specs()) {
    if (m.learned || !learned_only) v.push_back(m.name);
  }
  return v;
}
}  // namespace

const std::vector<std::string>& method_names() {
  static const std::vector<std::string> names = names_of(false);
  return names;
}

const std::vector<std::string>& learned_method_names() {
  static const std::vector<std::string> names = names_of(true);
  return names;
}

const MethodSpec* find_method_spec(const std::string& name) {
  for (const MethodSpec& m : method_specs()) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

MethodName split_method(const std::string& name) {
  const std::size_t at = name.find('@');
  if (at == std::string::npos) return {name, {}, {}};
  MethodName out{name.substr(0, at), name.substr(at + 1), {}};
  for (std::size_t from = 0;;) {
    const std::size_t plus = out.trained_on.find('+', from);
    out.sources.push_back(out.trained_on.substr(from, plus == std::string::npos ? std::string::npos : plus - from));
    if (plus == std::string::npos) break;
    from = plus + 1;
  }
  return out;
}

std::string transfer_error(const std::string& name, const std::vector<std::string>& layouts) {
  const MethodName n = split_method(name);
  const auto& learned = learned_method_names();
  const auto quoted = [](const std::string& v) { return "'" + v + "'"; };
  const auto join = [](const std::vector<std::string>& v) {
    std::string out;
    for (const std::string& x : v) out += (out.empty() ? "" : ", ") + x;
    return out;
  };
  if (std::find(learned.begin(), learned.end(), n.base) == learned.end())
    return "NAME@LAYOUT needs a learned method before the '@' (one of " + join(learned) + "), got " + quoted(n.base);
  for (std::size_t i = 0; i < n.sources.size(); ++i) {
    if (std::find(layouts.begin(), layouts.end(), n.sources[i]) == layouts.end())
      return "NAME@LAYOUT needs one of the scenario's layout names after the '@' (" + join(layouts) +
             "; several joined by '+'), got " + quoted(n.sources[i]);
    if (std::find(n.sources.begin(), n.sources.begin() + static_cast<std::ptrdiff_t>(i), n.sources[i]) !=
        n.sources.begin() + static_cast<std::ptrdiff_t>(i))
      return "NAME@A+B names layout " + quoted(n.sources[i]) + " twice";
  }
  return {};
}

const MethodSpec& method_spec(const std::string& name) {
  if (const MethodSpec* m = find_method_spec(split_method(name).base)) return *m;
  throw Error("unknown method '" + name + "'");
}

std::string method_display(const std::string& name) {
  const MethodName n = split_method(name);
  const std::string& display = method_spec(n.base).display;
  return n.trained_on.empty() ? display : display + " (trained on " + n.trained_on + ")";
}

std::unique_ptr<Planner> make_unlearned_planner(const MethodSpec& spec, const ReferenceDef& reference) {
  switch (spec.planner) {
    case PlannerKind::Random: return std::make_unique<RandomPlanner>();
    case PlannerKind::Forward: return std::make_unique<ForwardPlanner>();
    case PlannerKind::GreedyOracle: return std::make_unique<GreedyOraclePlanner>();
    case PlannerKind::Frontier: return std::make_unique<FrontierPlanner>();
    case PlannerKind::LookaheadOracle: return std::make_unique<LookaheadOraclePlanner>(reference.horizon);
    case PlannerKind::Nnql: break;
  }
  throw std::logic_error("method '" + spec.name + "' needs a trained model");
}

ModelExpectation model_expectation(const Scenario& s, const std::string& method) {
  const MethodSpec& spec = method_spec(method);
  ModelExpectation e;
  e.method = spec.name;
  e.kind = spec.state;
  e.ics = spec.ics;
  e.actions = ActionSet(s.actions).size();
  e.nnql = s.nnql;
  e.rrf = s.rrf;
  e.vpr = s.vpr;
  // Each training step adds at most one memory item.
  e.max_items = static_cast<std::uint64_t>(s.domain_shift.train_environments) *
                static_cast<std::uint64_t>(s.nnql.epochs) * static_cast<std::uint64_t>(s.episode.steps);
  return e;
}

}  // namespace amm
