// The executor contract (cluster/executor.h) against a plain loop: the items each rank
// gets, the order rank 0 receives them in, the root-only step, and an error in one item
// or step raised on every rank. The MpiExecutor runs over in-process ranks
// (tests/support/thread_cluster.h); the same contract checks (tests/support/
// executor_contract.h) run over MPI processes in tests/mpi/executor_mpi_test.cpp, and
// tests/mpi/mpi_test.sh runs whole `amm run`s over MPI.
#include "cluster/executor.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "cluster/work_split.h"
#include "core/atomic_file.h"
#include "core/binary_io.h"
#include "core/cancel.h"
#include "core/error.h"
#include "support/executor_contract.h"
#include "support/thread_cluster.h"

using namespace amm;
using namespace amm::testing;

namespace {

std::string what_of(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::exception& x) {
    return x.what();
  }
}

}  // namespace

TEST(LocalExecutor, SplitRunsEveryItemAtOnceAndEncodesNothing) {
  LocalExecutor ex;
  EXPECT_EQ(ex.ranks(), 1);
  EXPECT_TRUE(ex.root());
  for (const std::size_t n : {0u, 1u, 7u}) {
    const SplitSeen seen = split_once(ex, n, 5);
    ASSERT_EQ(seen.runs.size(), 1u);
    std::vector<std::size_t> all;
    for (std::size_t i = 0; i < n; ++i) all.push_back(i);
    EXPECT_EQ(seen.runs[0], all);
    EXPECT_TRUE(seen.encoded.empty());
    EXPECT_TRUE(seen.decoded.empty());
    EXPECT_EQ(seen.slots, plain_loop(n));
  }
}

TEST(LocalExecutor, RootStepCallsTheWorkAloneAndErrorsLeaveUnchanged) {
  LocalExecutor ex;
  int work = 0, shared = 0;
  ex.on_root([&] { ++work; },
             [&] {
               ++shared;
               return std::string("x");
             },
             [&](std::string_view) { ++shared; });
  EXPECT_EQ(work, 1);
  EXPECT_EQ(shared, 0);
  EXPECT_THROW(ex.on_root([] { throw FormatError("bad"); }), FormatError);
  EXPECT_THROW(ex.on_root([] { throw Cancelled(); }), Cancelled);
  EXPECT_THROW(ex.split(
                   3, 0, [](const std::vector<std::size_t>&) { throw IoError("disk"); },
                   [](std::size_t) { return std::string(); }, [](std::size_t, std::string_view) {}),
               IoError);
}

TEST(MpiExecutor, SplitGivesRankZeroEveryItemInItemOrder) {
  for (const int ranks : {1, 2, 3, 4}) {
    for (const std::size_t n : {0u, 1u, 2u, 7u, 13u}) {
      for (const std::size_t offset : {0u, 1u, 5u}) {
        std::vector<std::string> problems(static_cast<std::size_t>(ranks));
        const auto errors = run_ranks(ranks, [&](Cluster& c) {
          MpiExecutor ex(c);
          EXPECT_EQ(ex.ranks(), ranks);
          EXPECT_EQ(ex.root(), c.rank() == 0);
          problems[static_cast<std::size_t>(c.rank())] =
              split_problems(split_once(ex, n, offset), c.rank(), ranks, n, offset);
        });
        for (const auto& e : errors) ASSERT_FALSE(e) << what_of(e);
        for (const std::string& p : problems) EXPECT_EQ(p, "");
      }
    }
  }
}

TEST(MpiExecutor, RootStepRunsOnRankZeroAndEveryRankGetsItsBytes) {
  for (const int ranks : {1, 3}) {
    std::vector<std::string> problems(static_cast<std::size_t>(ranks));
    const auto errors = run_ranks(ranks, [&](Cluster& c) {
      MpiExecutor ex(c);
      problems[static_cast<std::size_t>(c.rank())] = root_problems(root_once(ex, c.rank()), c.rank(), ranks);
    });
    for (const auto& e : errors) ASSERT_FALSE(e) << what_of(e);
    for (const std::string& p : problems) EXPECT_EQ(p, "");
  }
}

// Item 4 failing on its owner, two failing ranks, rank 0's decode, the root step's work,
// an interrupted root step and an interrupted rank: each raised on every rank as the
// contract says (tests/support/executor_contract.h, failure_problems), at every rank
// count the failure needs up to 4.
TEST(MpiExecutor, EveryFailureIsRaisedOnEveryRank) {
  for (const Failure f : kFailures) {
    for (int ranks = failure_min_ranks(f); ranks <= 4; ++ranks) {
      std::vector<std::string> problems(static_cast<std::size_t>(ranks));
      const auto errors = run_ranks(ranks, [&](Cluster& c) {
        MpiExecutor ex(c);
        problems[static_cast<std::size_t>(c.rank())] =
            failure_problems(f, fail_once(ex, f, c.rank(), ranks), c.rank(), ranks);
        // The step raised everywhere: the ranks go on to the next step together.
        problems[static_cast<std::size_t>(c.rank())] += split_problems(split_once(ex, 5, 0), c.rank(), ranks, 5, 0);
      });
      for (const auto& e : errors) ASSERT_FALSE(e) << what_of(e);
      for (const std::string& p : problems) EXPECT_EQ(p, "") << failure_name(f) << ", " << ranks << " ranks";
    }
  }
}

// The checks above can fail: a rank that saw another rank's items, or a wrong exception.
TEST(MpiExecutor, TheContractChecksFindWrongViews) {
  SplitSeen seen;
  seen.runs = {{0, 2}};
  seen.slots = plain_loop(4);
  EXPECT_EQ(split_problems(seen, 0, 2, 4, 0), "split n 4 offset 0, rank 0 of 2: decoded [], not [1 3]\n");
  seen.runs = {{1, 3}};
  EXPECT_NE(split_problems(seen, 0, 2, 4, 0).find("run() got [1 3], not [0 2]"), std::string::npos);
  EXPECT_NE(root_problems(RootSeen{1, 0, "made on rank 0"}, 1, 2), "");
  EXPECT_EQ(root_problems(RootSeen{0, 0, "made on rank 0"}, 1, 2), "");
  const auto thrown = [](auto x) { return std::make_exception_ptr(x); };
  EXPECT_EQ(failure_problems(Failure::Item, thrown(RankFailed(1, "item 4 failed", true)), 0, 3), "");
  EXPECT_NE(failure_problems(Failure::Item, thrown(RankFailed(2, "item 4 failed", true)), 0, 3), "");
  EXPECT_NE(failure_problems(Failure::Item, thrown(IoError("item 4 failed")), 0, 3), "");  // rank 1 failed, not 0
  EXPECT_EQ(failure_problems(Failure::Item, thrown(IoError("item 4 failed")), 0, 2), "");  // 4 % 2 = 0
  EXPECT_NE(failure_problems(Failure::RootDecode, thrown(RankFailed(0, "cannot read", true)), 1, 2), "");
  EXPECT_NE(failure_problems(Failure::RootCancel, nullptr, 1, 2), "");
}

TEST(Executor, MakeExecutorIsLocalForOneProcess) {
  LocalCluster one;
  EXPECT_NE(dynamic_cast<LocalExecutor*>(make_executor(one).get()), nullptr);
  const auto errors =
      run_ranks(2, [&](Cluster& c) { EXPECT_NE(dynamic_cast<MpiExecutor*>(make_executor(c).get()), nullptr); });
  for (const auto& e : errors) ASSERT_FALSE(e) << what_of(e);
}
