// `amm render`: the models it trains are kept (--models DIR), and the browser viewer
// (--html FILE) it writes from the same replay as --trace.
#include "tests/support/cli_support.h"

namespace amm_cli_test {

// --models DIR without a matching model: the model is trained, kept in DIR under the name
// `amm run` uses, and the next render reuses it (no retraining: the file is not rewritten)
// with the same episode; it is the model `amm train` writes, byte for byte.
TEST_F(Cli, RenderKeepsTheModelItTrainsInTheModelsFolder) {
  const fs::path models = dir_ / "models";
  fs::create_directories(models);
  const std::string args =
      "render " + scenario_ + " --episode test:1 --method lmd_rrt_axis --models " + models.string();
  const std::string t1 = (dir_ / "t1.csv").string(), t2 = (dir_ / "t2.csv").string();
  ASSERT_EQ(run(args + " -q --trace " + t1).code, 0) << last_stderr();
  const fs::path kept = models / "circular__lmd_rrt_axis__seed5.ammmodel";
  ASSERT_TRUE(fs::is_regular_file(kept));
  const std::string trained = (dir_ / "trained.ammmodel").string();
  ASSERT_EQ(run("train " + scenario_ + " --method lmd_rrt_axis -q --out " + trained).code, 0) << last_stderr();
  EXPECT_EQ(amm::read_file(kept.string()), amm::read_file(trained));
  const auto written = fs::last_write_time(kept);
  ASSERT_EQ(run(args + " -q --trace " + t2).code, 0) << last_stderr();
  EXPECT_EQ(fs::last_write_time(kept), written) << "the kept model was rewritten (retrained?)";
  EXPECT_EQ(amm::read_file(t1), amm::read_file(t2));
  // No temporary file is left beside it.
  int files = 0;
  for (const auto& e : fs::directory_iterator(models)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
  // A damaged model is said aloud, retrained and replaced by a good one.
  std::string bytes = amm::read_file(kept.string());
  bytes[bytes.size() / 2] ^= 0x5a;
  std::ofstream(kept, std::ios::binary | std::ios::trunc) << bytes;
  ASSERT_EQ(run(args + " --trace " + t2).code, 0) << last_stderr();
  EXPECT_NE(last_stderr().find("not reusing"), std::string::npos) << last_stderr();
  EXPECT_EQ(amm::read_file(kept.string()), amm::read_file(trained));
  EXPECT_EQ(amm::read_file(t1), amm::read_file(t2));
}

// What cannot be kept is refused before training, with exit 2 and one line.
TEST_F(Cli, RenderRefusesAModelPathItCannotWrite) {
  const fs::path models = dir_ / "models";
  fs::create_directories(models / "circular__lmd_rrt_axis__seed5.ammmodel");  // a folder in its place
  const std::string trace = (dir_ / "t.csv").string();
  const Result r =
      run("render " + scenario_ + " --method lmd_rrt_axis --models " + models.string() + " --trace " + trace);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(last_stderr().find("circular__lmd_rrt_axis__seed5.ammmodel"), std::string::npos) << last_stderr();
  EXPECT_FALSE(fs::exists(trace));
  // Stale temporary files of a killed writer are removed, as `amm run` removes its own.
  fs::remove(models / "circular__lmd_rrt_axis__seed5.ammmodel");
  const fs::path stale = models / "circular__lmd_rrt_axis__seed5.ammmodel.tmp-999999999";
  std::ofstream(stale) << "partial";
  ASSERT_EQ(
      run("render " + scenario_ + " --method lmd_rrt_axis -q --models " + models.string() + " --trace " + trace).code,
      0)
      << last_stderr();
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::is_regular_file(models / "circular__lmd_rrt_axis__seed5.ammmodel"));
}

}  // namespace amm_cli_test

namespace amm_cli_test {

// --html writes one page from the same replay as --trace: its data hold the trace's rows.
TEST_F(Cli, RenderWritesABrowserViewer) {
  const std::string html = (dir_ / "ep.html").string(), trace = (dir_ / "ep.csv").string();
  ASSERT_EQ(
      run("render " + scenario_ + " --episode test:2 --method forward -q --html " + html + " --trace " + trace).code, 0)
      << last_stderr();
  const std::string page = amm::read_file(html);
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(page.find("\"method\":\"forward\""), std::string::npos);
  EXPECT_NE(page.find("\"method_label\":\"FORWARD (reference)\""), std::string::npos);
  // The last row's detected count is the last step's in the page.
  const std::vector<std::string> rows = lines(amm::read_file(trace));
  ASSERT_EQ(rows.size(), 22u);  // header and steps 0..20
  const std::vector<std::string_view> last = amm::split(rows.back(), ',');
  const std::size_t at = page.rfind("\"detected\":");
  ASSERT_NE(at, std::string::npos);
  EXPECT_EQ(page.substr(at + 11, last[7].size() + 1), std::string(last[7]) + ",");
  // Bad outputs are refused before the replay; --html alone is something to write.
  EXPECT_EQ(run("render " + scenario_ + " --method forward --html " + (dir_ / "no/x.html").string()).code, 2);
  EXPECT_EQ(run("render " + scenario_ + " --method forward --html " + dir_.string()).code, 2);
  const Result none = run("render " + scenario_ + " --method forward");
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(last_stderr().find("--html FILE"), std::string::npos) << last_stderr();
}

}  // namespace amm_cli_test
