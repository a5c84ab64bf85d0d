// The executor contract (cluster/executor.h) as steps every rank runs and checks it makes
// of its own view: the same steps and checks run over in-process ranks
// (tests/cluster/executor_test.cpp, tests/support/thread_cluster.h) and over real MPI
// processes (tests/mpi/executor_mpi_test.cpp under mpirun). Each check returns its
// problems as text, empty when the rank saw what the contract promises it; no check
// stops a rank before a step, so every rank asks for the same steps in the same order.
#pragma once

#include <cstddef>
#include <exception>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "cluster/executor.h"
#include "cluster/work_split.h"
#include "core/atomic_file.h"
#include "core/binary_io.h"
#include "core/cancel.h"
#include "core/error.h"

namespace amm::testing {

// An item's result: bytes of a length that varies with the item (none for some).
inline std::string item_bytes(std::size_t i) {
  return std::string(i % 4, static_cast<char>('a' + i % 26)) + std::to_string(i * i);
}

// The plain loop: every item's result in item order.
inline std::vector<std::string> plain_loop(std::size_t n) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n; ++i) out.push_back(item_bytes(i));
  return out;
}

// What one rank saw of a split: the items run() got (one entry per call), the items it
// encoded, the items it decoded (in call order), and its slots at the end.
struct SplitSeen {
  std::vector<std::vector<std::size_t>> runs;
  std::vector<std::size_t> encoded, decoded;
  std::vector<std::string> slots;
};

inline SplitSeen split_once(Executor& ex, std::size_t n, std::size_t offset) {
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

inline std::string list_text(const std::vector<std::size_t>& v) {
  std::string s = "[";
  for (const std::size_t i : v) {
    if (s.size() > 1) s += ' ';
    s += std::to_string(i);
  }
  return s + "]";
}

// Rank `rank` of `ranks`: run() got its own items (owner(offset + i) == rank) at once,
// ascending; it encoded them unless it is rank 0; only rank 0 decoded, the other ranks'
// items in item order, and ends with the plain loop's results.
inline std::string split_problems(const SplitSeen& s, int rank, int ranks, std::size_t n, std::size_t offset) {
  const std::string where = "split n " + std::to_string(n) + " offset " + std::to_string(offset) + ", rank " +
                            std::to_string(rank) + " of " + std::to_string(ranks) + ": ";
  std::vector<std::size_t> own, elsewhere;
  for (std::size_t i = 0; i < n; ++i) (owner(offset + i, ranks) == rank ? own : elsewhere).push_back(i);
  std::string p;
  if (s.runs.size() != 1) {
    p += where + std::to_string(s.runs.size()) + " run() calls, not 1\n";
  } else if (s.runs[0] != own) {
    p += where + "run() got " + list_text(s.runs[0]) + ", not " + list_text(own) + "\n";
  }
  const std::vector<std::size_t> encoded = rank == 0 ? std::vector<std::size_t>{} : own;
  if (s.encoded != encoded) p += where + "encoded " + list_text(s.encoded) + ", not " + list_text(encoded) + "\n";
  if (rank == 0) {
    if (s.decoded != elsewhere) p += where + "decoded " + list_text(s.decoded) + ", not " + list_text(elsewhere) + "\n";
    if (s.slots != plain_loop(n)) p += where + "the results are not the plain loop's\n";
  } else if (!s.decoded.empty()) {
    p += where + "decoded " + list_text(s.decoded) + " (only rank 0 decodes)\n";
  }
  return p;
}

// What one rank saw of a root step whose work makes "made on rank R".
struct RootSeen {
  int work = 0, encoded = 0;
  std::string value;
};

inline RootSeen root_once(Executor& ex, int rank) {
  RootSeen seen;
  ex.on_root(
      [&] {
        ++seen.work;
        seen.value = "made on rank " + std::to_string(rank);
      },
      [&] {
        ++seen.encoded;
        return seen.value;
      },
      [&](std::string_view bytes) { seen.value = std::string(bytes); });
  ex.on_root([] {});  // nothing to share: every rank still passes the step
  return seen;
}

// The work ran on rank 0 alone, encoded once there when others share the run, and every
// rank holds rank 0's value.
inline std::string root_problems(const RootSeen& s, int rank, int ranks) {
  const std::string where = "root step, rank " + std::to_string(rank) + " of " + std::to_string(ranks) + ": ";
  std::string p;
  if (s.work != (rank == 0 ? 1 : 0)) p += where + "the work ran " + std::to_string(s.work) + " times\n";
  if (s.encoded != (rank == 0 && ranks > 1 ? 1 : 0)) p += where + "encoded " + std::to_string(s.encoded) + " times\n";
  if (s.value != "made on rank 0") p += where + "holds '" + s.value + "'\n";
  return p;
}

// Steps that fail somewhere, and what each rank must throw after them.
enum class Failure {
  Item,         // item 4 of 9 throws IoError on its owner (4 % ranks)
  TwoRanks,     // ranks 0 and 2 throw (IoError, runtime_error): rank 0's wins (3+ ranks)
  RootDecode,   // rank 0's decode of the others' bytes throws FormatError (2+ ranks)
  RootWork,     // a root step's work throws IoError
  RootCancel,   // a root step is interrupted (Cancelled)
  Interrupted,  // the last rank's run() is interrupted (Cancelled) (2+ ranks)
};
inline constexpr Failure kFailures[] = {Failure::Item,     Failure::TwoRanks,   Failure::RootDecode,
                                        Failure::RootWork, Failure::RootCancel, Failure::Interrupted};
inline const char* failure_name(Failure f) {
  switch (f) {
    case Failure::Item: return "item";
    case Failure::TwoRanks: return "two ranks";
    case Failure::RootDecode: return "rank 0's decode";
    case Failure::RootWork: return "root work";
    case Failure::RootCancel: return "root cancelled";
    case Failure::Interrupted: return "interrupted";
  }
  return "?";
}
// The rank count a failure needs.
inline int failure_min_ranks(Failure f) {
  return f == Failure::TwoRanks ? 3 : f == Failure::RootDecode || f == Failure::Interrupted ? 2 : 1;
}

// Runs the failing step on this rank; returns what it threw (nullptr: nothing).
inline std::exception_ptr fail_once(Executor& ex, Failure f, int rank, int ranks) {
  const auto none = [](std::size_t) { return std::string("bytes"); };
  const auto ignore = [](std::size_t, std::string_view) {};
  try {
    switch (f) {
      case Failure::Item:
        ex.split(
            9, 0,
            [](const std::vector<std::size_t>& mine) {
              for (const std::size_t i : mine) {
                if (i == 4) throw IoError("item 4 failed");
              }
            },
            none, ignore);
        break;
      case Failure::TwoRanks:
        ex.split(
            6, 0,
            [rank](const std::vector<std::size_t>&) {
              if (rank == 0) throw IoError("rank 0's item");
              if (rank == 2) throw std::runtime_error("rank 2's item");
            },
            none, ignore);
        break;
      case Failure::RootDecode:
        ex.split(
            4, 0, [](const std::vector<std::size_t>&) {}, none,
            [](std::size_t, std::string_view) { throw FormatError("cannot read"); });
        break;
      case Failure::RootWork: ex.on_root([] { throw IoError("cannot write"); }); break;
      case Failure::RootCancel: ex.on_root([] { throw Cancelled(); }); break;
      case Failure::Interrupted:
        ex.split(
            3, 0,
            [rank, ranks](const std::vector<std::size_t>&) {
              if (rank == ranks - 1) throw Cancelled();
            },
            none, ignore);
        break;
    }
  } catch (...) {
    return std::current_exception();
  }
  return nullptr;
}

// The contract: the smallest failing rank's error is raised on every rank, rank 0
// rethrowing its own exception, every other rank RankFailed (with the failing rank, its
// message and whether it was bad input: IoError is, FormatError is not), or Cancelled when the failing rank was
// interrupted.
inline std::string failure_problems(Failure f, const std::exception_ptr& e, int rank, int ranks) {
  const std::string where = std::string("failure '") + failure_name(f) + "', rank " + std::to_string(rank) + " of " +
                            std::to_string(ranks) + ": ";
  if (!e) return where + "nothing was thrown\n";
  if (f == Failure::RootCancel || f == Failure::Interrupted) {
    try {
      std::rethrow_exception(e);
    } catch (const Cancelled&) {
      return "";
    } catch (...) {
    }
    return where + "not Cancelled\n";
  }
  const int failing = f == Failure::Item ? 4 % ranks : 0;
  const std::string message = f == Failure::Item ? "item 4 failed" : f == Failure::TwoRanks ? "rank 0's item" : "";
  try {
    std::rethrow_exception(e);
  } catch (const RankFailed& x) {
    if (rank == 0 && failing == 0) return where + "RankFailed, not rank 0's own exception\n";
    std::string p;
    if (x.rank != failing) p += where + "RankFailed names rank " + std::to_string(x.rank) + "\n";
    if (x.input != (f != Failure::RootDecode))  // IoError is bad input (exit 2), FormatError ours
      p += where + "RankFailed carries the wrong kind (input or ours)\n";
    if (!message.empty() && std::string(x.what()) != "rank " + std::to_string(failing) + ": " + message)
      p += where + "RankFailed says '" + x.what() + "'\n";
    return p;
  } catch (const FormatError&) {
    if (rank == 0 && f == Failure::RootDecode) return "";
  } catch (const IoError&) {
    if (rank == 0 && failing == 0 && f != Failure::RootDecode) return "";
  } catch (...) {
  }
  return where + "threw the wrong exception\n";
}

}  // namespace amm::testing
