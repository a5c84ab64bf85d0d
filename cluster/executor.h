// The executor a run's phases are handed to (docs/DESIGN.md, "Runs, stages, figures";
// docs/SCALING.md): the one place that knows how many processes share the run.
//
// Promise: a phase asks for one of two steps, and gets the same result for any rank count.
// - on_root(work, encode, decode): `work` runs on rank 0 alone (the only rank that touches
//   files). When other ranks share the run, encode() runs on rank 0 after work and its
//   bytes reach every other rank's decode(); on one process neither is called.
// - split(n, offset, run, encode, decode): items 0..n-1, item i done by rank
//   owner(offset + i, ranks()) (cluster/work_split.h). Each rank's run() gets all of its
//   items at once, ascending (one process: 0..n-1), so it can spread them over its
//   threads; they write their results into their own slots. An item done on another rank
//   reaches rank 0 as that rank's encode(i) bytes, given to decode(i, bytes) on rank 0 in
//   item order. Rank 0 ends with every item's result; the others with their own.
// On one process (LocalExecutor) work() and run() are called directly: nothing is
// encoded, nothing caught, an exception leaves unchanged. Over several (MpiExecutor) a
// failure anywhere in a step (an exception in work, run, encode or rank 0's decode, or
// Ctrl-C) is raised on every rank at the end of that step, the smallest failing rank's
// winning: rank 0 rethrows its own exception, every other rank throws RankFailed (or
// Cancelled), so no rank waits forever for another. (The other ranks' decode after a root
// step runs once the step is over: a failure there is that rank's alone, and `amm` ends
// every rank then, cli/amm.cpp.) Every rank must ask for the same steps in the same order
// with the same n and offset.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace amm {

class Cluster;

class Executor {
 public:
  using Work = std::function<void()>;
  using Encode = std::function<std::string()>;
  using Decode = std::function<void(std::string_view)>;
  using Run = std::function<void(const std::vector<std::size_t>& items)>;
  using EncodeItem = std::function<std::string(std::size_t item)>;
  using DecodeItem = std::function<void(std::size_t item, std::string_view bytes)>;

  virtual ~Executor() = default;
  // The processes that share the run, and whether this one is rank 0 (it alone reads and
  // writes files and ends with every result).
  virtual int ranks() const = 0;
  virtual bool root() const = 0;
  // A step of rank 0 alone; what the other ranks need of it travels by encode/decode
  // (either may be empty: nothing to share).
  void on_root(const Work& work, const Encode& encode = {}, const Decode& decode = {}) {
    root_step(work, encode, decode);
  }
  // Items 0..n-1 split over the ranks by owner(offset + i, ranks()).
  void split(std::size_t n, std::size_t offset, const Run& run, const EncodeItem& encode, const DecodeItem& decode) {
    split_step(n, offset, run, encode, decode);
  }

 private:
  virtual void root_step(const Work& work, const Encode& encode, const Decode& decode) = 0;
  virtual void split_step(std::size_t n, std::size_t offset, const Run& run, const EncodeItem& encode,
                          const DecodeItem& decode) = 0;
};

// One process: every step runs here, directly.
class LocalExecutor final : public Executor {
 public:
  int ranks() const override { return 1; }
  bool root() const override { return true; }

 private:
  void root_step(const Work& work, const Encode&, const Decode&) override { work(); }
  void split_step(std::size_t n, std::size_t offset, const Run& run, const EncodeItem&, const DecodeItem&) override;
};

// The ranks of a Cluster (MPI, from make_cluster(); the tests give it an in-process one):
// every step is a checked collective (checked_broadcast, checked_gather), its results
// travel as the phase's bytes.
class MpiExecutor final : public Executor {
 public:
  explicit MpiExecutor(Cluster& cluster) : cluster_(cluster) {}
  int ranks() const override;
  bool root() const override;

 private:
  void root_step(const Work& work, const Encode& encode, const Decode& decode) override;
  void split_step(std::size_t n, std::size_t offset, const Run& run, const EncodeItem& encode,
                  const DecodeItem& decode) override;
  Cluster& cluster_;
};

// The executor of `cluster`: a LocalExecutor for one process, else an MpiExecutor over it.
std::unique_ptr<Executor> make_executor(Cluster& cluster);

}  // namespace amm
