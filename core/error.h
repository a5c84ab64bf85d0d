// The one error hierarchy of amm.
//
// Promise: everything amm throws on purpose is an amm::Error. Its two kinds decide the
// program's exit status (cli/amm.cpp): an InputError is bad usage or bad input (a file,
// a path, a value; exit 2, the message alone), a Cancelled is the user's Ctrl-C (exit
// 130), any other Error (and any other exception) is a failure of ours (exit 1). Each
// module derives its own error from one of the two (ScenarioError, LayoutError,
// ModelError, ...), so callers catch the module's type where they handle it and the
// base where they only report it; a module lets another module's error pass through
// unchanged and wraps it only to add context to its message (a file name). The message
// says what was wrong and, for files, names the file.
#pragma once

#include <stdexcept>

namespace amm {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Bad usage or input: the user can fix it (exit 2).
struct InputError : Error {
  using Error::Error;
};

// The work was interrupted (core/cancel.h; exit 130).
struct Cancelled : Error {
  Cancelled() : Error("interrupted") {}
};

}  // namespace amm
