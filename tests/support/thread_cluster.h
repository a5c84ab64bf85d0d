// An in-process cluster for tests: N ranks as N threads of one process, each with its own
// Cluster, passing byte strings point to point as the MPI one does (cluster/work_split.cpp:
// gather sends to rank 0, broadcast sends from it). It lets the MpiExecutor, and a whole
// run over it, be tested with several ranks where MPI is not built or not run (the
// sanitizer builds).
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "cluster/work_split.h"

namespace amm::testing {

// The mailboxes of one in-process cluster: one queue per (from, to) pair.
class ThreadHub {
 public:
  explicit ThreadHub(int ranks) : ranks_(ranks) {}
  int ranks() const { return ranks_; }
  void send(int from, int to, std::string bytes) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      boxes_[{from, to}].push_back(std::move(bytes));
    }
    ready_.notify_all();
  }
  // Waits for the next message from `from` to `to`; a test that would wait forever (a
  // rank that skipped a step) ends the program instead of hanging.
  std::string recv(int from, int to) {
    std::unique_lock<std::mutex> lock(mutex_);
    std::deque<std::string>& box = boxes_[{from, to}];
    if (!ready_.wait_for(lock, std::chrono::minutes(5), [&] { return !box.empty(); })) {
      std::fprintf(stderr, "thread cluster: rank %d waited 5 minutes for rank %d\n", to, from);
      std::abort();
    }
    std::string bytes = std::move(box.front());
    box.pop_front();
    return bytes;
  }

 private:
  int ranks_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::map<std::pair<int, int>, std::deque<std::string>> boxes_;
};

class ThreadCluster final : public Cluster {
 public:
  ThreadCluster(ThreadHub& hub, int rank) : hub_(hub), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return hub_.ranks(); }
  std::vector<std::string> gather(const std::string& mine) override {
    if (rank_ != 0) {
      hub_.send(rank_, 0, mine);
      return {};
    }
    std::vector<std::string> all{mine};
    for (int r = 1; r < size(); ++r) all.push_back(hub_.recv(r, 0));
    return all;
  }
  std::string broadcast(const std::string& bytes) override {
    if (rank_ != 0) return hub_.recv(0, rank_);
    for (int r = 1; r < size(); ++r) hub_.send(0, r, bytes);
    return bytes;
  }
  void barrier() override {
    gather("");
    broadcast("");
  }
  [[noreturn]] void abort(int) override { std::abort(); }

 private:
  ThreadHub& hub_;
  int rank_;
};

// Runs body(rank's cluster) on `ranks` threads, one per rank, and returns what each
// rank's body threw (null: nothing), in rank order.
inline std::vector<std::exception_ptr> run_ranks(int ranks, const std::function<void(Cluster&)>& body) {
  ThreadHub hub(ranks);
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(ranks));
  std::vector<std::thread> threads;
  for (int r = 0; r < ranks; ++r) {
    threads.emplace_back([&, r] {
      ThreadCluster cluster(hub, r);
      try {
        body(cluster);
      } catch (...) {
        errors[static_cast<std::size_t>(r)] = std::current_exception();
      }
    });
  }
  for (std::thread& t : threads) t.join();
  return errors;
}

}  // namespace amm::testing
