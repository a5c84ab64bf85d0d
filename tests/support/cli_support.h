// The `amm` program under test (tests/cli/): a fixture that runs it (AMM_BIN, set by CTest)
// in a fresh folder with a small scenario, and what it printed.
#pragma once

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>

#include "config/method.h"
#include "config/scenario.h"
#include "core/atomic_file.h"
#include "core/binary_io.h"
#include "core/cancel.h"
#include "core/def_check.h"
#include "core/text.h"
#include "experiment/experiment.h"
#include "learning/model.h"
#include "learning/nnql.h"
#include "perception/local_map.h"
#include "sim/layout.h"
#include "vpr/place_classes.h"

namespace fs = std::filesystem;

// A named namespace (not an anonymous one): the fixture must be one class in every test
// file of the program, or GoogleTest refuses a suite split over files.
namespace amm_cli_test {

struct Result {
  int code = -1;
  std::string out;
};

// Each test process has its own stderr file (ctest runs tests in parallel).
inline std::string stderr_path() {
  return (std::filesystem::temp_directory_path() / ("amm_cli_stderr_" + std::to_string(::getpid()))).string();
}

inline Result run(const std::string& args) {
  const char* bin = std::getenv("AMM_BIN");
  if (!bin) return {};
  const std::string cmd = std::string(bin) + " " + args + " 2>" + stderr_path();
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline std::string last_stderr() { return amm::read_file(stderr_path()); }

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::getenv("AMM_BIN")) GTEST_SKIP() << "AMM_BIN not set (run through ctest)";
    dir_ = fs::temp_directory_path() / ("amm_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    scenario_ = (dir_ / "tiny.yaml").string();
    std::ofstream(scenario_) << "name: tiny\nseed: 5\nlayouts: [circular, road]\n"
                                "domain_shift: {train_environments: 10, test_environments: 6}\n"
                                "episode: {steps: 20}\n";
  }
  void TearDown() override {
    fs::remove_all(dir_);
    fs::remove(stderr_path());
  }
  fs::path dir_;
  std::string scenario_;
};

// The amm program started in the background (stdout to /dev/null, stderr to the test's
// file), for tests that send it signals.
inline pid_t spawn(const std::string& args) {
  const std::string cmd = "exec " + std::string(std::getenv("AMM_BIN")) + " " + args + " >/dev/null 2>" + stderr_path();
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

// Exit status of `pid` within `seconds` (-1: killed by a signal, -2: still running, so killed).
inline int wait_exit(pid_t pid, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return -2;
}

// Waits until `pid` is the amm program (not the shell that starts it) and catches
// SIGINT (its handler is installed), at most `seconds`.
inline bool catches_sigint(pid_t pid, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/status");
    std::string line;
    bool amm = false;
    while (std::getline(in, line)) {
      if (line.rfind("Name:", 0) == 0) amm = amm::trim(std::string_view(line).substr(5)) == "amm";
      if (amm && line.rfind("SigCgt:", 0) == 0 && (std::stoull(line.substr(7), nullptr, 16) & (1ULL << (SIGINT - 1))))
        return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

inline bool is_fifo_path(const fs::path& p) { return fs::is_fifo(fs::symlink_status(p)); }

inline std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  for (auto v : amm::split(s, '\n')) {
    if (!v.empty()) out.emplace_back(v);
  }
  return out;
}

// The hardening tests (docs/RELIABILITY.md): one per defect class.
using Hardening = Cli;

// Helpers of the hardening tests.
inline std::string one_err() {
  const std::string err = last_stderr();
  return err;
}

inline void expect_one_line(const std::string& err, const std::string& what) {
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << what << ": " << err;
}

// Rewrites a model file's scenario hash (bytes 12..19), optionally patches bytes, and
// recomputes the checksum: a file whose envelope is valid and whose contents are not.
inline void forge_model(const std::string& path, std::uint64_t hash, std::size_t at = 0,
                        const std::string& patch = "") {
  std::string b = amm::read_file(path);
  for (int i = 0; i < 8; ++i) b[12 + i] = static_cast<char>((hash >> (8 * i)) & 0xff);
  if (!patch.empty()) b.replace(at, patch.size(), patch);
  const std::uint64_t sum = amm::fnv1a64(std::string_view(b).substr(0, b.size() - 8));
  for (int i = 0; i < 8; ++i) b[b.size() - 8 + i] = static_cast<char>((sum >> (8 * i)) & 0xff);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << b;
}

}  // namespace amm_cli_test

using namespace amm_cli_test;
