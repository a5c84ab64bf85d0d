// What a callable throws: the message of the error type E it throws, or "(no error)".
#pragma once

#include <string>

#include "core/error.h"

namespace amm::test {

template <class E = InputError, class F>
std::string error_of_type(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "(no error)";
}

// What constructing a T from a default Def after edit(def) throws (an InputError).
template <class T, class Def, class Edit>
std::string refused(Edit&& edit) {
  Def def;
  edit(def);
  return error_of_type([&] { T t(def); });
}

}  // namespace amm::test
