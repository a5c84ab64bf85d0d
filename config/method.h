// The NBV methods the experiment compares.
//
// Promise: every method name maps to one fixed recipe: its planner (random or NNQL),
// its state (RRF of the LMD, or the raw code) and the ICS mode of its perception
// (which is also its action frame).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "episode/planner.h"
#include "episode/reference_planners.h"
#include "learning/model.h"
#include "learning/nnql.h"
#include "perception/ics.h"

namespace amm {

enum class PlannerKind { Random, Nnql, Forward, GreedyOracle, Frontier, LookaheadOracle };

struct MethodSpec {
  std::string name;      // as in scenario files and curves.csv
  std::string display;   // as in figures (the paper's names)
  bool learned = false;  // an NNQL planner with a trained model
  StateKind state = StateKind::Rrf;
  IcsMode ics = IcsMode::None;
  PlannerKind planner = PlannerKind::Random;
  // A reference policy (forward, greedy_oracle, frontier, lookahead_oracle): drawn dashed, listed apart, never one
  // of the paper's methods (docs/DESIGN.md, "Reference policies").
  bool reference = false;
};

// The one list of methods; every other list of method names derives from it.
const std::vector<MethodSpec>& method_specs();
// The names of method_specs(), in its order: every method's, and the learned ones'.
const std::vector<std::string>& method_names();
const std::vector<std::string>& learned_method_names();
// The method named `name`, or null: what callers with a user's name ask.
const MethodSpec* find_method_spec(const std::string& name);
// For names already checked (a loaded scenario's methods): an unknown name is our
// failure, an amm::Error (core/error.h). A transfer name NAME@LAYOUT gives NAME's spec.
const MethodSpec& method_spec(const std::string& name);

// A scenario's method is a registered name, or a transfer NAME@LAYOUT: the learned method
// NAME with the model that the scenario's layout LAYOUT trains (its environments, its
// replicate seed), tested on every layout beside NAME (docs/SCENARIOS.md, "methods").
// Layout names have no '@' or '+', so the split is unique. `trained_on` is empty for a
// registered name.
struct MethodName {
  std::string base, trained_on;
  // The layouts after the '@', split at '+': a cross-layout transfer NAME@A+B trains one
  // model on the training environments of A and B together (docs/SCENARIOS.md,
  // "Transfers"). Empty for a registered name; one for NAME@LAYOUT.
  std::vector<std::string> sources;
};
MethodName split_method(const std::string& name);
// What is wrong with a transfer name (one with an '@') in a scenario whose layouts are
// `layouts`; empty when nothing is: a learned method before the '@', after it one or more
// distinct layout names of the scenario joined by '+'.
std::string transfer_error(const std::string& name, const std::vector<std::string>& layouts);
// What figures call a method: the spec's display name, "(trained on LAYOUT)" after a transfer's.
std::string method_display(const std::string& name);

// A fresh planner of a method that needs no model (random and the reference policies);
// std::logic_error for a learned method. `reference` sets the reference policies
// (lookahead_oracle's horizon).
std::unique_ptr<Planner> make_unlearned_planner(const MethodSpec& spec, const ReferenceDef& reference = {});

struct Scenario;
// What a model file of learned method `method` must hold for scenario `s` (its state
// kind, ICS mode, action count, NNQL and RRF parameters): a model is data from outside.
ModelExpectation model_expectation(const Scenario& s, const std::string& method);

}  // namespace amm
