// Splitting a run's independent units over the processes of a cluster (docs/SCALING.md):
// the transport, the split rule and the failure protocol under the MpiExecutor
// (cluster/executor.h), which is what a run's phases use.
//
// Promise: a Cluster is a set of `size()` processes that each run the same program; only
// rank 0 touches the file system for results. owner(i, n) is the one place that decides
// which rank does unit i: a pure function of the unit's index and the rank count, so
// every rank knows every assignment without asking. checked_gather() runs one rank's
// part of a phase and collects every rank's result at rank 0; a failure on any rank
// (an exception, or Ctrl-C) makes every rank throw after the phase, the smallest
// failing rank's error winning, so no rank waits forever for another.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"

namespace amm {

class Cluster {
 public:
  virtual ~Cluster() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Every rank's bytes, in rank order, on rank 0; an empty vector elsewhere.
  virtual std::vector<std::string> gather(const std::string& mine) = 0;
  // Rank 0's `bytes` on every rank (the argument is ignored elsewhere).
  virtual std::string broadcast(const std::string& bytes) = 0;
  virtual void barrier() = 0;
  // Ends every rank at once (a last resort: errors normally travel by checked_gather).
  [[noreturn]] virtual void abort(int exit_code) = 0;
  bool root() const { return rank() == 0; }
};

// One process: rank 0 of 1.
class LocalCluster final : public Cluster {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  std::vector<std::string> gather(const std::string& mine) override { return {mine}; }
  std::string broadcast(const std::string& bytes) override { return bytes; }
  void barrier() override {}
  [[noreturn]] void abort(int exit_code) override;
};

// Whether this program was built with MPI (CMake option AMM_MPI).
bool mpi_available();
// The MPI cluster when the process was started by mpirun or srun (and built with MPI),
// else a LocalCluster. MPI is initialized here, once, and finalized at exit.
std::unique_ptr<Cluster> make_cluster(int& argc, char**& argv);
// The rank a launcher (mpirun, srun, hydra) gave this process, from its environment
// (OMPI_COMM_WORLD_RANK, PMIX_RANK, PMI_RANK), without starting MPI; 0 when there is
// none. The commands that do not split their work run on rank 0 alone.
int launcher_rank();

// The rank that does unit `index` of a list split over `ranks` processes (round robin).
inline int owner(std::size_t index, int ranks) { return static_cast<int>(index % static_cast<std::size_t>(ranks)); }

// Another rank's failure, raised on every rank but the failing one. Its kind (input or
// ours) travels as a flag: the failing rank's own exception stays on that rank.
struct RankFailed : Error {
  RankFailed(int rank, const std::string& what, bool input)
      : Error("rank " + std::to_string(rank) + ": " + what), rank(rank), input(input) {}
  int rank;
  bool input;  // bad input (exit 2) rather than a failure of ours (exit 1)
};

// Runs `work` here and returns every rank's result on rank 0 (empty elsewhere). If every
// rank's work succeeded, rank 0 then runs `at_root` (when given) on the results, inside
// the phase. If any of these threw, every rank throws after the phase, the smallest
// failing rank's error winning: rank 0 its own exception, the others RankFailed (or
// Cancelled, when the failing rank was interrupted; the failing rank itself leaves with
// the same kind of error, rank 0 reports it).
std::vector<std::string> checked_gather(Cluster& cluster, const std::function<std::string()>& work,
                                        const std::function<void(const std::vector<std::string>&)>& at_root = {});
// Rank 0 computes `work` and every rank gets its result; a failure there is raised on
// every rank as in checked_gather().
std::string checked_broadcast(Cluster& cluster, const std::function<std::string()>& work);

}  // namespace amm
