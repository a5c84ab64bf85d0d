#include "core/cancel.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>

namespace amm {
namespace {
std::atomic<bool> g_cancel{false};
std::atomic<bool> g_exit_at_once{false};

constexpr int kSlots = 64;
constexpr std::size_t kPathMax = 4096;
// State per slot: 0 free, 1 being written, 2 holds a path.
std::atomic<int> g_state[kSlots];
char g_paths[kSlots][kPathMax];

void remove_temp_files() {
  for (int i = 0; i < kSlots; ++i) {
    if (g_state[i].load() == 2) ::unlink(g_paths[i]);  // async-signal-safe
  }
}

void say_interrupted() {
  static const char msg[] = "amm: interrupted\n";
  const ssize_t n = ::write(2, msg, sizeof msg - 1);
  (void)n;
}

extern "C" void on_sigint(int) {
  if (g_exit_at_once.load() || g_cancel.exchange(true)) {
    remove_temp_files();
    say_interrupted();
    _exit(130);
  }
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
void set_interrupt_exits(bool on) { g_exit_at_once.store(on); }

TempFileGuard::TempFileGuard(const std::string& path) {
  if (path.size() >= kPathMax) return;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (g_state[i].compare_exchange_strong(expected, 1)) {
      std::memcpy(g_paths[i], path.c_str(), path.size() + 1);
      g_state[i].store(2);
      slot_ = i;
      return;
    }
  }
}

TempFileGuard::~TempFileGuard() {
  if (slot_ >= 0) g_state[slot_].store(0);
}

}  // namespace amm
