// The executor contract (cluster/executor.h) against a plain loop: the items each rank
// gets, the order rank 0 receives them in, the root-only step, and an error in one item
// or step raised on every rank. The MpiExecutor runs over in-process ranks
// (tests/support/thread_cluster.h); tests/mpi/mpi_test.sh runs it over MPI in `amm run`.
#include "cluster/executor.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include "cluster/work_split.h"
#include "core/atomic_file.h"
#include "core/binary_io.h"
#include "core/cancel.h"
#include "core/error.h"
#include "support/thread_cluster.h"

using namespace amm;
using amm::testing::run_ranks;

namespace {

// An item's result: bytes of a length that varies with the item (none for some).
std::string item_bytes(std::size_t i) {
  return std::string(i % 4, static_cast<char>('a' + i % 26)) + std::to_string(i * i);
}

// What the split gives, by rank: the items run() got, the items encoded, the items rank 0
// decoded (in call order), and the slots at the end.
struct SplitSeen {
  std::vector<std::vector<std::size_t>> runs;  // one entry per run() call
  std::vector<std::size_t> encoded, decoded;
  std::vector<std::string> slots;
};

SplitSeen split_once(Executor& ex, std::size_t n, std::size_t offset) {
  SplitSeen seen;
  seen.slots.assign(n, "");
  ex.split(
      n, offset,
      [&](const std::vector<std::size_t>& mine) {
        seen.runs.push_back(mine);
        for (const std::size_t i : mine) seen.slots[i] = item_bytes(i);
      },
      [&](std::size_t i) {
        seen.encoded.push_back(i);
        return seen.slots[i];
      },
      [&](std::size_t i, std::string_view bytes) {
        seen.decoded.push_back(i);
        seen.slots[i] = std::string(bytes);
      });
  return seen;
}

// The plain loop: every item's result in item order.
std::vector<std::string> plain_loop(std::size_t n) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n; ++i) out.push_back(item_bytes(i));
  return out;
}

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
        std::vector<SplitSeen> seen(static_cast<std::size_t>(ranks));
        const auto errors = run_ranks(ranks, [&](Cluster& c) {
          MpiExecutor ex(c);
          EXPECT_EQ(ex.ranks(), ranks);
          EXPECT_EQ(ex.root(), c.rank() == 0);
          seen[static_cast<std::size_t>(c.rank())] = split_once(ex, n, offset);
        });
        for (const auto& e : errors) ASSERT_FALSE(e) << what_of(e);
        const std::string where =
            "ranks " + std::to_string(ranks) + ", n " + std::to_string(n) + ", offset " + std::to_string(offset);
        for (int r = 0; r < ranks; ++r) {
          const SplitSeen& s = seen[static_cast<std::size_t>(r)];
          std::vector<std::size_t> own;  // owner(offset + i) == r, ascending
          for (std::size_t i = 0; i < n; ++i) {
            if ((offset + i) % static_cast<std::size_t>(ranks) == static_cast<std::size_t>(r)) own.push_back(i);
          }
          ASSERT_EQ(s.runs.size(), 1u) << where;
          EXPECT_EQ(s.runs[0], own) << where << ", rank " << r;
          // Rank 0 keeps its results in their slots; every other rank encodes each of its
          // items once, and only rank 0 decodes.
          EXPECT_EQ(s.encoded, r == 0 ? std::vector<std::size_t>{} : own) << where << ", rank " << r;
          if (r != 0) {
            EXPECT_TRUE(s.decoded.empty()) << where;
          }
        }
        std::vector<std::size_t> elsewhere;
        for (std::size_t i = 0; i < n; ++i) {
          if ((offset + i) % static_cast<std::size_t>(ranks) != 0) elsewhere.push_back(i);
        }
        EXPECT_EQ(seen[0].decoded, elsewhere) << where;  // in item order
        EXPECT_EQ(seen[0].slots, plain_loop(n)) << where;
      }
    }
  }
}

TEST(MpiExecutor, RootStepRunsOnRankZeroAndEveryRankGetsItsBytes) {
  for (const int ranks : {1, 3}) {
    std::atomic<int> work{0}, encoded{0};
    std::vector<std::string> got(static_cast<std::size_t>(ranks), "-");
    const auto errors = run_ranks(ranks, [&](Cluster& c) {
      MpiExecutor ex(c);
      std::string value;  // rank 0 makes it, the others receive it
      ex.on_root(
          [&] {
            ++work;
            value = "made on rank " + std::to_string(c.rank());
          },
          [&] {
            ++encoded;
            return value;
          },
          [&](std::string_view bytes) { value = std::string(bytes); });
      got[static_cast<std::size_t>(c.rank())] = value;
      ex.on_root([] {});  // nothing to share: every rank still passes the step
    });
    for (const auto& e : errors) ASSERT_FALSE(e) << what_of(e);
    EXPECT_EQ(work, 1);
    EXPECT_EQ(encoded, ranks > 1 ? 1 : 0);  // one process shares nothing
    for (const std::string& v : got) EXPECT_EQ(v, "made on rank 0");
  }
}

TEST(MpiExecutor, AnErrorInOneItemIsRaisedOnEveryRank) {
  // Item 4 of 9 (offset 0) is rank 1's over 3 ranks; rank 2's items are fine.
  const auto errors = run_ranks(3, [&](Cluster& c) {
    MpiExecutor ex(c);
    ex.split(
        9, 0,
        [&](const std::vector<std::size_t>& mine) {
          for (const std::size_t i : mine) {
            if (i == 4) throw IoError("item 4 failed");
          }
        },
        [](std::size_t) { return std::string("ok"); }, [](std::size_t, std::string_view) {});
    ADD_FAILURE() << "rank " << c.rank() << " went on after the failed step";
  });
  for (int r = 0; r < 3; ++r) {
    ASSERT_TRUE(errors[static_cast<std::size_t>(r)]) << "rank " << r;
    try {
      std::rethrow_exception(errors[static_cast<std::size_t>(r)]);
    } catch (const RankFailed& e) {
      EXPECT_EQ(e.rank, 1);
      EXPECT_TRUE(e.input);  // an IoError is an input error: exit 2 on every rank
      EXPECT_STREQ(e.what(), "rank 1: item 4 failed");
    } catch (...) {
      ADD_FAILURE() << "rank " << r << ": not RankFailed";
    }
  }
}

TEST(MpiExecutor, RankZeroRethrowsItsOwnErrorAndTheSmallestFailingRankWins) {
  // Ranks 0 and 2 both fail their items: rank 0's error wins, as its own exception there.
  const auto errors = run_ranks(3, [&](Cluster& c) {
    MpiExecutor ex(c);
    ex.split(
        6, 0,
        [&](const std::vector<std::size_t>&) {
          if (c.rank() == 0) throw IoError("rank 0's item");
          if (c.rank() == 2) throw std::runtime_error("rank 2's item");
        },
        [](std::size_t) { return std::string(); }, [](std::size_t, std::string_view) {});
  });
  EXPECT_THROW(std::rethrow_exception(errors[0]), IoError);
  for (int r = 1; r < 3; ++r) {
    try {
      std::rethrow_exception(errors[static_cast<std::size_t>(r)]);
    } catch (const RankFailed& e) {
      EXPECT_EQ(e.rank, 0);
      EXPECT_TRUE(e.input);
    } catch (...) {
      ADD_FAILURE() << "rank " << r << ": not RankFailed";
    }
  }
}

TEST(MpiExecutor, FailuresInRankZerosDecodeAndRootStepReachEveryRank) {
  // Rank 0 cannot read what rank 1 sent (decode throws inside the step).
  auto errors = run_ranks(2, [&](Cluster& c) {
    MpiExecutor ex(c);
    ex.split(
        4, 0, [](const std::vector<std::size_t>&) {}, [](std::size_t) { return std::string("bytes"); },
        [](std::size_t, std::string_view) { throw FormatError("cannot read"); });
  });
  EXPECT_THROW(std::rethrow_exception(errors[0]), FormatError);
  EXPECT_THROW(std::rethrow_exception(errors[1]), RankFailed);
  // The root step's work fails, and an interrupted root step is Cancelled everywhere.
  errors = run_ranks(3, [&](Cluster& c) { MpiExecutor(c).on_root([] { throw IoError("cannot write"); }); });
  EXPECT_THROW(std::rethrow_exception(errors[0]), IoError);
  for (int r = 1; r < 3; ++r) EXPECT_THROW(std::rethrow_exception(errors[static_cast<std::size_t>(r)]), RankFailed);
  errors = run_ranks(3, [&](Cluster& c) { MpiExecutor(c).on_root([] { throw Cancelled(); }); });
  for (const auto& e : errors) EXPECT_THROW(std::rethrow_exception(e), Cancelled);
}

TEST(MpiExecutor, AnInterruptedRankStopsEveryRank) {
  const auto errors = run_ranks(3, [&](Cluster& c) {
    MpiExecutor ex(c);
    ex.split(
        3, 0,
        [&](const std::vector<std::size_t>&) {
          if (c.rank() == 2) throw Cancelled();
        },
        [](std::size_t) { return std::string(); }, [](std::size_t, std::string_view) {});
  });
  for (const auto& e : errors) EXPECT_THROW(std::rethrow_exception(e), Cancelled);
}

TEST(Executor, MakeExecutorIsLocalForOneProcess) {
  LocalCluster one;
  EXPECT_NE(dynamic_cast<LocalExecutor*>(make_executor(one).get()), nullptr);
  const auto errors =
      run_ranks(2, [&](Cluster& c) { EXPECT_NE(dynamic_cast<MpiExecutor*>(make_executor(c).get()), nullptr); });
  for (const auto& e : errors) ASSERT_FALSE(e) << what_of(e);
}
