#include "core/cancel.h"

#include <atomic>
#include <csignal>
#include <unistd.h>

namespace amm {
namespace {
std::atomic<bool> g_cancel{false};

extern "C" void on_sigint(int) {
  if (g_cancel.exchange(true)) _exit(130);
}
}  // namespace

void install_interrupt_handler() {
  struct sigaction sa {};
  sa.sa_handler = on_sigint;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool cancel_requested() { return g_cancel.load(std::memory_order_relaxed); }
void request_cancel() { g_cancel.store(true); }
void reset_cancel() { g_cancel.store(false); }
void throw_if_cancelled() {
  if (cancel_requested()) throw Cancelled();
}

}  // namespace amm
