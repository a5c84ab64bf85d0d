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

}  // namespace amm::test
