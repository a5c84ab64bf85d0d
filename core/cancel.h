// Cooperative cancellation: Ctrl-C sets a flag that long work polls.
//
// Promise: after install_interrupt_handler(), the first SIGINT (or SIGTERM) only
// raises the flag (work stops at its next check and throws Cancelled); a second one
// removes the registered temporary files and exits at once with status 130. With
// set_interrupt_exits(true) (commands that write nothing before their result is
// complete) the first one already exits with 130.
#pragma once

#include <string>

#include "core/error.h"

namespace amm {

// Cancelled (core/error.h) is what throw_if_cancelled() throws.
void install_interrupt_handler();
bool cancel_requested();
void request_cancel();  // what SIGINT does; also for tests
void reset_cancel();
// Throws Cancelled when cancellation was requested.
void throw_if_cancelled();
// The first interrupt exits at once (status 130, "amm: interrupted" on stderr).
void set_interrupt_exits(bool on);

// A temporary file the interrupt handler removes before it exits (at most 64 at a
// time; paths up to 4095 bytes; others are simply not registered). The destructor
// unregisters it (it does not remove the file).
class TempFileGuard {
 public:
  explicit TempFileGuard(const std::string& path);
  ~TempFileGuard();
  TempFileGuard(const TempFileGuard&) = delete;
  TempFileGuard& operator=(const TempFileGuard&) = delete;

 private:
  int slot_ = -1;
};

}  // namespace amm
