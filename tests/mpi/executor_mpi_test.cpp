// The executor contract over real MPI processes (registered by tests/CMakeLists.txt as
// mpi.executor.N when AMM_MPI is on and mpirun exists):
//   mpirun -n N executor_mpi_test N
// Every rank runs the steps of tests/support/executor_contract.h on the MpiExecutor of
// make_cluster() (Open MPI's transport, not the in-process one of the unit tests) and
// checks its own view: the split at several sizes and offsets, the root step, and every
// failure raised on every rank, each followed by a split that must work. A rank whose
// view breaks the contract prints it and exits 1, so mpirun fails; a program not started
// by `mpirun -n N` (another rank count) fails too, instead of passing on one process.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <string>

#include "cluster/executor.h"
#include "cluster/work_split.h"
#include "support/executor_contract.h"

using namespace amm;
using namespace amm::testing;

int main(int argc, char** argv) {
  try {
    const std::unique_ptr<Cluster> cluster = make_cluster(argc, argv);
    const int want = argc > 1 ? std::atoi(argv[1]) : 0;
    const int rank = cluster->rank(), ranks = cluster->size();
    std::string problems;
    if (ranks != want || want < 2) {
      problems =
          "started with " + std::to_string(ranks) + " ranks, not by mpirun -n " + std::to_string(want) + " (N >= 2)\n";
    } else {
      MpiExecutor ex(*cluster);
      if (ex.ranks() != ranks || ex.root() != (rank == 0)) problems += "the executor's ranks are not the cluster's\n";
      for (const std::size_t n : {0u, 1u, 2u, 7u, 13u})
        for (const std::size_t offset : {0u, 1u, 5u})
          problems += split_problems(split_once(ex, n, offset), rank, ranks, n, offset);
      problems += root_problems(root_once(ex, rank), rank, ranks);
      for (const Failure f : kFailures) {
        if (ranks < failure_min_ranks(f)) continue;
        problems += failure_problems(f, fail_once(ex, f, rank, ranks), rank, ranks);
        problems += split_problems(split_once(ex, 5, 0), rank, ranks, 5, 0);
      }
    }
    if (!problems.empty()) {
      std::fprintf(stderr, "rank %d:\n%s", rank, problems.c_str());
      return 1;
    }
    if (rank == 0) std::printf("executor contract holds over %d MPI ranks\n", ranks);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "executor_mpi_test: %s\n", e.what());
    return 1;
  }
}
