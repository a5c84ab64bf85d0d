#include "cluster/executor.h"

#include "cluster/work_split.h"
#include "core/binary_io.h"
#include "core/error.h"

namespace amm {

void LocalExecutor::split_step(std::size_t n, std::size_t, const Run& run, const EncodeItem&, const DecodeItem&) {
  std::vector<std::size_t> all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = i;
  run(all);
}

int MpiExecutor::ranks() const { return cluster_.size(); }

bool MpiExecutor::root() const { return cluster_.root(); }

void MpiExecutor::root_step(const Work& work, const Encode& encode, const Decode& decode) {
  const bool share = cluster_.size() > 1;
  const std::string bytes = checked_broadcast(cluster_, [&] {
    work();
    return share && encode ? encode() : std::string();
  });
  if (!cluster_.root() && decode) decode(bytes);
}

void MpiExecutor::split_step(std::size_t n, std::size_t offset, const Run& run, const EncodeItem& encode,
                             const DecodeItem& decode) {
  const int ranks = cluster_.size(), me = cluster_.rank();
  const auto owner_of = [&](std::size_t i) { return owner(offset + i, ranks); };
  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < n; ++i) {
    if (owner_of(i) == me) mine.push_back(i);
  }
  // A rank's message: its items' bytes in item order, each behind its length.
  checked_gather(
      cluster_,
      [&] {
        run(mine);
        ByteWriter w;
        if (me == 0) return w.data();  // rank 0's results are in their slots already
        for (const std::size_t i : mine) {
          const std::string bytes = encode(i);
          w.u64(bytes.size());
          w.bytes(bytes);
        }
        return w.data();
      },
      [&](const std::vector<std::string>& shards) {
        std::vector<ByteReader> from;
        for (const std::string& shard : shards) from.emplace_back(shard);
        for (std::size_t i = 0; i < n; ++i) {
          const int r = owner_of(i);
          if (r == 0) continue;
          ByteReader& in = from[static_cast<std::size_t>(r)];
          decode(i, in.bytes(in.u64()));
        }
        for (std::size_t r = 1; r < from.size(); ++r) {
          if (from[r].remaining() != 0) throw Error("rank " + std::to_string(r) + " sent more than its items");
        }
      });
}

std::unique_ptr<Executor> make_executor(Cluster& cluster) {
  if (cluster.size() == 1) return std::make_unique<LocalExecutor>();
  return std::make_unique<MpiExecutor>(cluster);
}

}  // namespace amm
