// The NBV methods the experiment compares (SPEC 7).
//
// Promise: every method name maps to one fixed recipe: its planner (random or NNQL),
// its state (RRF of the LMD, or the raw code) and the ICS mode of its perception
// (which is also its action frame).
#pragma once

#include <string>
#include <vector>

#include "agent/ics.h"
#include "agent/model.h"
#include "agent/nnql.h"

namespace amm {

struct MethodSpec {
  std::string name;     // as in scenario files and curves.csv
  std::string display;  // as in figures (the paper's names)
  bool learned = false;
  StateKind state = StateKind::Rrf;
  IcsMode ics = IcsMode::None;
};

const std::vector<MethodSpec>& method_specs();
// Throws std::invalid_argument for an unknown name.
const MethodSpec& method_spec(const std::string& name);

struct Scenario;
// What a model file of learned method `method` must hold for scenario `s` (its state
// kind, ICS mode, action count, NNQL and RRF parameters): a model is data from outside.
ModelExpectation model_expectation(const Scenario& s, const std::string& method);

}  // namespace amm
