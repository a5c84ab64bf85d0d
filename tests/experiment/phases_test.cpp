// The run as phases handed to an executor (experiment/experiment.cpp, cluster/executor.h):
// a run over in-process ranks (tests/support/thread_cluster.h, the MpiExecutor as under
// mpirun) writes the one-process run's bytes, fresh and resumed, and only rank 0 returns
// results. tests/mpi/mpi_test.sh checks the same over MPI; this one also runs in the
// sanitizer builds, where the MPI tests do not.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <string>

#include "cluster/executor.h"
#include "core/atomic_file.h"
#include "core/progress.h"
#include "experiment/experiment.h"
#include "support/thread_cluster.h"

using namespace amm;
using amm::testing::run_ranks;

namespace {

namespace fs = std::filesystem;

// Two replicates of two layouts, two learned methods and a transfer (a model shared by
// units of two layouts), few episodes.
Scenario ranks_scenario() {
  Scenario s;
  s.name = "ranks";
  s.seed = 5;
  s.seeds = 2;
  for (LayoutType t : {LayoutType::Circular, LayoutType::Road}) {
    LayoutDef d;
    d.type = t;
    d.name = layout_type_name(t);
    s.layouts.push_back(d);
  }
  s.domain_shift.train_environments = 10;
  s.domain_shift.test_environments = 5;
  s.episode.steps = 10;
  s.vpr.classes = 20;
  s.methods = {"random", "lmd_code", "lmd_rrt_axis", "lmd_code@circular"};
  return s;
}

// Every file under `dir` by its relative path, with its bytes.
std::map<std::string, std::string> files_of(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = read_file(e.path().string());
  }
  return out;
}

// `amm run`'s outputs of `s` into `out`, over `ranks` in-process ranks (0: one process,
// no executor). Returns rank 0's summary without wall times.
std::string run_over(const Scenario& s, const std::string& out, int ranks) {
  if (ranks == 0) {
    const ExperimentResult r = run_experiment(s, RunOptions{2, out, ""});
    write_outputs(out, s, r);
    return summary_json(s, r, false);
  }
  std::string summary;
  const auto errors = run_ranks(ranks, [&](Cluster& c) {
    MpiExecutor ex(c);
    const ExperimentResult r = run_experiment(s, RunOptions{1, out, "", &ex});
    EXPECT_EQ(r.seeds.size(), 2u);
    if (c.rank() != 0) {
      EXPECT_TRUE(r.runs.empty());  // only rank 0 has every episode
      return;
    }
    write_outputs(out, s, r);
    summary = summary_json(s, r, false);
  });
  for (const auto& e : errors) EXPECT_FALSE(e) << "a rank failed";
  return summary;
}

struct Quiet {  // progress bars of several ranks at once are noise
  ProgressMode was = progress_mode();
  Quiet() { set_progress_mode(ProgressMode::Off); }
  ~Quiet() { set_progress_mode(was); }
};

}  // namespace

TEST(Phases, InProcessRanksWriteTheOneProcessBytes) {
  const Quiet quiet;
  const Scenario s = ranks_scenario();
  const fs::path dir = fs::temp_directory_path() / ("amm_phases_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string one = run_over(s, (dir / "one").string(), 0);
  const auto reference = files_of(dir / "one");
  ASSERT_TRUE(reference.count("models/circular__lmd_code__seed5.ammmodel"));
  ASSERT_TRUE(reference.count("stages/road__seed6__lmd_code@circular.test.csv"));
  for (const int ranks : {2, 3}) {  // (one process is the LocalExecutor: make_executor())
    const fs::path out = dir / ("ranks" + std::to_string(ranks));
    EXPECT_EQ(run_over(s, out.string(), ranks), one) << ranks << " ranks";
    const auto files = files_of(out);
    EXPECT_EQ(files.size(), reference.size()) << ranks << " ranks";
    for (const auto& [name, bytes] : reference) {
      if (name == "summary.json") continue;  // wall times (compared above without them)
      EXPECT_TRUE(files.count(name) && files.at(name) == bytes) << name << " differs over " << ranks << " ranks";
    }
  }
  // Resumed over 3 ranks from a half-finished folder: two stages of one unit gone, and a
  // model another unit still needs.
  const fs::path part = dir / "ranks3";
  fs::remove(part / "stages/road__seed6__lmd_code.test.csv");
  fs::remove(part / "stages/road__seed6__random.test.csv");
  fs::remove(part / "models/road__lmd_code__seed6.ammmodel");
  EXPECT_EQ(run_over(s, part.string(), 3), one);
  const auto resumed = files_of(part);
  for (const auto& [name, bytes] : reference) {
    if (name != "summary.json") {
      EXPECT_TRUE(resumed.count(name) && resumed.at(name) == bytes) << name << " (resumed)";
    }
  }
  fs::remove_all(dir);
}
