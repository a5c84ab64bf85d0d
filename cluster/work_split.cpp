#include "cluster/work_split.h"

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <thread>

#include "core/cancel.h"
#include "core/error.h"

#ifdef AMM_MPI
#include <mpi.h>
#endif

namespace amm {

void LocalCluster::abort(int exit_code) { std::_Exit(exit_code); }

namespace {

// A phase's outcome on one rank: 'o' + result, 'c' (interrupted), or 'e' + input flag
// + message.
std::string ok_record(const std::string& result) { return "o" + result; }

struct Attempt {
  std::string record;
  std::exception_ptr error;  // this rank's own failure
};

Attempt attempt(const std::function<std::string()>& work) {
  Attempt a;
  try {
    a.record = ok_record(work());
  } catch (const Cancelled&) {
    a.record = "c";
    a.error = std::current_exception();
  } catch (const InputError& e) {
    a.record = std::string("e1") + e.what();
    a.error = std::current_exception();
  } catch (const std::exception& e) {
    a.record = std::string("e0") + e.what();
    a.error = std::current_exception();
  }
  return a;
}

// Every rank learns the verdict (empty: all went well; else "<rank> <record>") and the
// failure is raised on each.
void settle(Cluster& cluster, const std::string& verdict_at_root, const Attempt& mine) {
  const std::string verdict = cluster.size() == 1 ? verdict_at_root : cluster.broadcast(verdict_at_root);
  if (verdict.empty()) return;
  const std::size_t space = verdict.find(' ');
  const int rank = std::atoi(verdict.substr(0, space).c_str());
  const std::string record = verdict.substr(space + 1);
  if (rank == cluster.rank() && mine.error) {
    if (rank == 0) std::rethrow_exception(mine.error);
    // Rank 0 reports it; this rank leaves quietly with the same exit status.
    if (record[0] == 'c') throw Cancelled();
    throw RankFailed(rank, record.substr(2), record[1] == '1');
  }
  if (record[0] == 'c') throw Cancelled();
  throw RankFailed(rank, record.substr(2), record[1] == '1');
}

}  // namespace

std::vector<std::string> checked_gather(Cluster& cluster, const std::function<std::string()>& work,
                                        const std::function<void(const std::vector<std::string>&)>& at_root) {
  // Test hook (tests/mpi/mpi_test.sh): the rank named by AMM_FAIL_RANK fails its first
  // gathered phase, as a rank that ran out of memory would.
  const char* fail_rank = cluster.size() > 1 ? std::getenv("AMM_FAIL_RANK") : nullptr;
  const bool inject = fail_rank && std::atoi(fail_rank) == cluster.rank();
  const Attempt mine = attempt(inject ? std::function<std::string()>([]() -> std::string {
    throw std::runtime_error("injected failure (AMM_FAIL_RANK)");
  })
                                      : work);
  std::vector<std::string> records = cluster.gather(mine.record);
  std::string verdict;
  for (std::size_t r = 0; r < records.size() && verdict.empty(); ++r) {
    if (records[r][0] != 'o') verdict = std::to_string(r) + " " + records[r];
  }
  for (std::string& rec : records) rec.erase(0, 1);
  // Rank 0's own step after the gather fails as rank 0's part of the phase.
  Attempt collected;
  if (verdict.empty() && at_root && cluster.root()) {
    collected = attempt([&] {
      at_root(records);
      return std::string();
    });
    if (collected.error) verdict = "0 " + collected.record;
  }
  settle(cluster, verdict, collected.error ? collected : mine);
  return records;
}

std::string checked_broadcast(Cluster& cluster, const std::function<std::string()>& work) {
  Attempt mine;
  if (cluster.root()) mine = attempt(work);
  const std::string record = cluster.size() == 1 ? mine.record : cluster.broadcast(mine.record);
  if (record[0] != 'o') {
    if (cluster.root()) std::rethrow_exception(mine.error);
    if (record[0] == 'c') throw Cancelled();
    throw RankFailed(0, record.substr(2), record[1] == '1');
  }
  return record.substr(1);
}

int launcher_rank() {
  for (const char* v : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"}) {
    if (const char* text = std::getenv(v)) {
      char* end = nullptr;
      const long r = std::strtol(text, &end, 10);
      if (end != text && *end == '\0' && r > 0 && r < (1L << 30)) return static_cast<int>(r);
    }
  }
  return 0;
}

#ifdef AMM_MPI

namespace {

// Waits for a request without spinning a core: a rank that waits for another must leave
// the processor to the ones computing (ranks may share cores).
void wait(MPI_Request& request) {
  int done = 0;
  auto pause = std::chrono::microseconds(50);
  for (;;) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return;
    std::this_thread::sleep_for(pause);
    if (pause < std::chrono::milliseconds(5)) pause *= 2;
  }
}

constexpr int kSizeTag = 1, kDataTag = 2;
constexpr std::size_t kChunk = std::size_t{1} << 30;  // MPI counts are ints

void send_bytes(const std::string& bytes, int to) {
  std::uint64_t n = bytes.size();
  MPI_Request req;
  MPI_Isend(&n, 1, MPI_UINT64_T, to, kSizeTag, MPI_COMM_WORLD, &req);
  wait(req);
  for (std::size_t at = 0; at < bytes.size(); at += kChunk) {
    const int count = static_cast<int>(std::min(kChunk, bytes.size() - at));
    MPI_Isend(bytes.data() + at, count, MPI_BYTE, to, kDataTag, MPI_COMM_WORLD, &req);
    wait(req);
  }
}

std::string recv_bytes(int from) {
  std::uint64_t n = 0;
  MPI_Request req;
  MPI_Irecv(&n, 1, MPI_UINT64_T, from, kSizeTag, MPI_COMM_WORLD, &req);
  wait(req);
  std::string bytes(n, '\0');
  for (std::size_t at = 0; at < bytes.size(); at += kChunk) {
    const int count = static_cast<int>(std::min<std::size_t>(kChunk, bytes.size() - at));
    MPI_Irecv(bytes.data() + at, count, MPI_BYTE, from, kDataTag, MPI_COMM_WORLD, &req);
    wait(req);
  }
  return bytes;
}

class MpiCluster final : public Cluster {
 public:
  MpiCluster(int& argc, char**& argv) {
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiCluster() override { MPI_Finalize(); }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  std::vector<std::string> gather(const std::string& mine) override {
    if (rank_ != 0) {
      send_bytes(mine, 0);
      return {};
    }
    std::vector<std::string> all{mine};
    for (int r = 1; r < size_; ++r) all.push_back(recv_bytes(r));
    return all;
  }
  std::string broadcast(const std::string& bytes) override {
    if (rank_ != 0) return recv_bytes(0);
    for (int r = 1; r < size_; ++r) send_bytes(bytes, r);
    return bytes;
  }
  void barrier() override {
    gather("");
    broadcast("");
  }
  [[noreturn]] void abort(int exit_code) override {
    MPI_Abort(MPI_COMM_WORLD, exit_code);
    std::_Exit(exit_code);
  }

 private:
  int rank_ = 0, size_ = 1;
};

// Started by a launcher: Open MPI's mpirun, or a PMI/PMIx launcher (srun, hydra).
bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"}) {
    if (std::getenv(v)) return true;
  }
  return false;
}

}  // namespace

bool mpi_available() { return true; }

std::unique_ptr<Cluster> make_cluster(int& argc, char**& argv) {
  if (!launched_by_mpi()) return std::make_unique<LocalCluster>();
  return std::make_unique<MpiCluster>(argc, argv);
}

#else

bool mpi_available() { return false; }

std::unique_ptr<Cluster> make_cluster(int&, char**&) { return std::make_unique<LocalCluster>(); }

#endif

}  // namespace amm
