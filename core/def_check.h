// Checks for the modules' Def structs' validate().
//
// Promise: each check throws InputError (core/error.h) "WHAT must be RULE, got VALUE"
// when the value breaks the rule (NaN breaks every one) and does nothing otherwise. A
// Def's validate() states what its consumer relies on (sizes it indexes by, divisors,
// loop steps), so a Def built in code is refused as clearly as one read from a scenario
// file; the scenario loader's ranges (config/schema.cpp) are the user-facing,
// often stricter, limits (docs/DESIGN.md, "Configuration").
#pragma once

namespace amm {

// lo <= v <= hi.
void check_closed(double v, double lo, double hi, const char* what);
// 0 < v <= hi (hi defaults to "any finite value").
void check_positive(double v, const char* what);
void check_positive(double v, double hi, const char* what);
// v >= lo and finite.
void check_at_least(double v, double lo, const char* what);
// `def` after def.validate(), for constructors' member initializers.
template <class Def>
const Def& validated(const Def& def) {
  def.validate();
  return def;
}

// Throws "WHAT RULE" (for rules that are not a range).
[[noreturn]] void fail_def(const char* what, const char* rule);

}  // namespace amm
