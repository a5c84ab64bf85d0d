// Progress of long work on stderr.
//
// Promise: on a terminal, one redrawn bar line (at most 10 redraws a second); otherwise
// (a pipe, a CI log) a plain line per new tenth done (at most one a second) or every
// 10 seconds, and a last line when finished. Thread-safe advance().
// Nothing is printed in mode Off.
#pragma once

#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace amm {

enum class ProgressMode { Auto, Bar, Lines, Off };
void set_progress_mode(ProgressMode mode);
ProgressMode progress_mode();

class ProgressBar {
 public:
  ProgressBar(std::string label, std::size_t total);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void advance(std::size_t k = 1);
  // Prints the final state (100% and elapsed time) once.
  void finish();

 private:
  void draw(bool final);

  std::string label_;
  std::size_t total_;
  std::size_t done_ = 0;
  bool bar_ = false;
  bool enabled_ = true;
  bool finished_ = false;
  std::size_t last_line_decile_ = 0;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::mutex mutex_;
};

}  // namespace amm
