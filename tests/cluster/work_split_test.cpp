// The split rule and the checked collectives (cluster/work_split.h), on one process and on
// in-process ranks (tests/support/thread_cluster.h).
#include "cluster/work_split.h"

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/binary_io.h"
#include "core/cancel.h"
#include "core/error.h"
#include "support/thread_cluster.h"

using namespace amm;
using amm::testing::run_ranks;

TEST(WorkSplit, OwnerIsRoundRobin) {
  EXPECT_EQ(owner(0, 1), 0);
  EXPECT_EQ(owner(5, 1), 0);
  EXPECT_EQ(owner(4, 3), 1);
  EXPECT_EQ(owner(8, 3), 2);
}

TEST(WorkSplit, OneProcessClusterRethrowsTheOriginalError) {
  LocalCluster one;
  EXPECT_EQ(checked_gather(one, [] { return std::string("x"); }), std::vector<std::string>{"x"});
  EXPECT_EQ(checked_broadcast(one, [] { return std::string("y"); }), "y");
  EXPECT_THROW(checked_gather(one, []() -> std::string { throw FormatError("bad"); }), FormatError);
  EXPECT_THROW(checked_broadcast(one, []() -> std::string { throw Cancelled(); }), Cancelled);
  EXPECT_THROW(
      checked_gather(
          one, [] { return std::string("x"); }, [](const std::vector<std::string>&) { throw IoError("at root"); }),
      IoError);
}

TEST(WorkSplit, GatherRunsRankZerosStepOnEveryRanksResultsInsideThePhase) {
  std::vector<std::string> seen;
  const auto errors = run_ranks(3, [&](Cluster& c) {
    const std::vector<std::string> all = checked_gather(
        c, [&] { return "r" + std::to_string(c.rank()); },
        [&](const std::vector<std::string>& results) { seen = results; });
    EXPECT_EQ(all, c.rank() == 0 ? seen : std::vector<std::string>{});
  });
  for (const auto& e : errors) EXPECT_FALSE(e);
  EXPECT_EQ(seen, (std::vector<std::string>{"r0", "r1", "r2"}));
  // Rank 0's step fails: every rank throws, rank 0 its own error.
  const auto failed = run_ranks(3, [&](Cluster& c) {
    checked_gather(
        c, [] { return std::string(); }, [](const std::vector<std::string>&) { throw IoError("at root"); });
  });
  EXPECT_THROW(std::rethrow_exception(failed[0]), IoError);
  EXPECT_THROW(std::rethrow_exception(failed[1]), RankFailed);
  EXPECT_THROW(std::rethrow_exception(failed[2]), RankFailed);
}
