// Errors of the place-recognition module.
//
// Promise: everything vpr/ rejects (a bad configuration, a bad or unreadable place-classes
// file, an RRF that cannot be built) is reported as a VprError whose message says what was
// wrong and, for files, names the file. Nothing in vpr/ aborts on bad input.
#pragma once

#include "core/error.h"

namespace amm {

struct VprError : InputError {
  using InputError::InputError;
};

}  // namespace amm
