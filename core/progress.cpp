#include "core/progress.h"

#include <unistd.h>

#include <cstdio>

namespace amm {
namespace {
ProgressMode g_mode = ProgressMode::Auto;
}

void set_progress_mode(ProgressMode mode) { g_mode = mode; }
ProgressMode progress_mode() { return g_mode; }

ProgressBar::ProgressBar(std::string label, std::size_t total) : label_(std::move(label)), total_(total) {
  start_ = last_draw_ = std::chrono::steady_clock::now();
  switch (g_mode) {
    case ProgressMode::Off: enabled_ = false; break;
    case ProgressMode::Bar: bar_ = true; break;
    case ProgressMode::Lines: bar_ = false; break;
    case ProgressMode::Auto: bar_ = isatty(STDERR_FILENO) != 0; break;
  }
}

ProgressBar::~ProgressBar() {
  std::lock_guard<std::mutex> lock(mutex_);
  // A bar left unfinished (an error or Ctrl-C) still ends its line.
  if (enabled_ && bar_ && !finished_) std::fputc('\n', stderr);
}

void ProgressBar::advance(std::size_t k) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += k;
  if (!enabled_ || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  if (bar_) {
    if (now - last_draw_ >= std::chrono::milliseconds(100) || done_ == total_) {
      last_draw_ = now;
      draw(false);
    }
  } else {
    const std::size_t decile = total_ ? done_ * 10 / total_ : 10;
    // A line per new tenth, at most one a second (quick work prints only its last line).
    if ((decile > last_line_decile_ && decile < 10 && now - last_draw_ >= std::chrono::seconds(1)) ||
        now - last_draw_ >= std::chrono::seconds(10)) {
      last_line_decile_ = decile;
      last_draw_ = now;
      draw(false);
    }
  }
}

void ProgressBar::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!enabled_ || finished_) return;
  finished_ = true;
  draw(true);
  if (bar_) std::fputc('\n', stderr);
}

void ProgressBar::draw(bool final) {
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double frac = total_ ? static_cast<double>(done_) / static_cast<double>(total_) : 1.0;
  if (bar_) {
    constexpr int width = 30;
    const int filled = static_cast<int>(frac * width + 0.5);
    std::string bar(filled, '#');
    bar.resize(width, '.');
    const double eta = frac > 0 && !final ? secs * (1 - frac) / frac : 0.0;
    std::fprintf(stderr, "\r%-28s [%s] %3d%% %zu/%zu %.1fs%s", label_.c_str(), bar.c_str(),
                 static_cast<int>(frac * 100), done_, total_, secs,
                 final ? "     " : (" eta " + std::to_string(static_cast<int>(eta)) + "s ").c_str());
  } else {
    std::fprintf(stderr, "%s: %zu/%zu (%d%%) %.1fs%s\n", label_.c_str(), done_, total_, static_cast<int>(frac * 100),
                 secs, final ? " done" : "");
  }
  std::fflush(stderr);
}

}  // namespace amm
