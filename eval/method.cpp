#include "eval/method.h"

#include <stdexcept>

#include "agent/action_set.h"
#include "eval/scenario.h"

namespace amm {

const std::vector<MethodSpec>& method_specs() {
  static const std::vector<MethodSpec> specs{
      {"random", "RANDOM", false, StateKind::Rrf, IcsMode::None},
      {"lmd_rrt_none", "LMD+RRT w/o adjust", true, StateKind::Rrf, IcsMode::None},
      {"lmd_rrt_axis", "LMD+RRT w/ adjust axis", true, StateKind::Rrf, IcsMode::Axis},
      {"lmd_rrt_axis_origin", "LMD+RRT w/ adjust axis+origin", true, StateKind::Rrf, IcsMode::AxisOrigin},
      {"lmd_code", "LMD code (no VPR)", true, StateKind::Code, IcsMode::AxisOrigin},
  };
  return specs;
}

const MethodSpec& method_spec(const std::string& name) {
  for (const MethodSpec& m : method_specs()) {
    if (m.name == name) return m;
  }
  throw std::invalid_argument("unknown method '" + name + "'");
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
  return e;
}

}  // namespace amm
