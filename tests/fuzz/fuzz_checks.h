// What every fuzz target checks of an error it catches, and how it reports a bug.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <string>

namespace amm::fuzz {

// Reports a broken promise and aborts, so that libFuzzer keeps the input as a crash.
[[noreturn]] inline void bug(const char* target, const char* what, const std::string& detail) {
  std::fprintf(stderr, "%s_fuzz: %s\n%s\n", target, what, detail.c_str());
  std::abort();
}

// An error message must be one line that starts with one of `locations` (the file's or
// the override's name) and is at most `max_size` bytes long.
inline void check_error_line(const char* target, const std::string& msg, std::initializer_list<const char*> locations,
                             std::size_t max_size = std::string::npos) {
  if (msg.find('\n') != std::string::npos || msg.find('\r') != std::string::npos) {
    bug(target, "error message is not one line", msg);
  }
  bool located = false;
  for (const char* l : locations) located = located || msg.rfind(l, 0) == 0;
  if (!located) bug(target, "error message has no location", msg);
  if (msg.size() > max_size) bug(target, "error message is not cut", msg.substr(0, 200));
}

}  // namespace amm::fuzz
