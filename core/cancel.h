// Cooperative cancellation: Ctrl-C sets a flag that long work polls.
//
// Promise: after install_interrupt_handler(), the first SIGINT only raises the flag
// (work stops at its next check and throws Cancelled); a second SIGINT exits at once.
#pragma once

#include <stdexcept>

namespace amm {

struct Cancelled : std::runtime_error {
  Cancelled() : std::runtime_error("interrupted") {}
};

void install_interrupt_handler();
bool cancel_requested();
void request_cancel();  // what SIGINT does; also for tests
void reset_cancel();
// Throws Cancelled when cancellation was requested.
void throw_if_cancelled();

}  // namespace amm
