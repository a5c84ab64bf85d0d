// End-to-end tests of the `amm` program (the binary is passed in AMM_BIN by CTest).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>

#include "core/atomic_file.h"
#include "core/text.h"

namespace fs = std::filesystem;

namespace {

struct Result {
  int code = -1;
  std::string out;
};

Result run(const std::string& args) {
  const char* bin = std::getenv("AMM_BIN");
  if (!bin) return {};
  const std::string cmd = std::string(bin) + " " + args + " 2>/tmp/amm_cli_test_stderr";
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string last_stderr() { return amm::read_file("/tmp/amm_cli_test_stderr"); }

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::getenv("AMM_BIN")) GTEST_SKIP() << "AMM_BIN not set (run through ctest)";
    dir_ = fs::temp_directory_path() / ("amm_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    scenario_ = (dir_ / "tiny.yaml").string();
    std::ofstream(scenario_) << "name: tiny\nseed: 5\nlayouts: [circular, road]\n"
                                "domain_shift: {train_environments: 10, test_environments: 6}\n"
                                "episode: {steps: 20}\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::string scenario_;
};

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  for (auto v : amm::split(s, '\n')) {
    if (!v.empty()) out.emplace_back(v);
  }
  return out;
}

}  // namespace

TEST_F(Cli, HelpAndVersion) {
  EXPECT_EQ(run("--help").code, 0);
  const Result v = run("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.out.find("amm "), std::string::npos);
  EXPECT_EQ(run("scan --help").code, 0);
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("frobnicate").code, 2);
}

TEST_F(Cli, ValidateOkAndBad) {
  const Result ok = run("validate " + scenario_);
  EXPECT_EQ(ok.code, 0);
  EXPECT_EQ(ok.out, "ok " + scenario_ + "\n");
  const std::string bad = (dir_ / "bad.yaml").string();
  std::ofstream(bad) << "layouts: [circular]\nrobot:\n  orf: {max_rang: 5}\n";
  const Result r = run("validate " + bad);
  EXPECT_EQ(r.code, 2);
  const std::string err = last_stderr();
  EXPECT_NE(err.find(bad + ":3:"), std::string::npos) << err;
  EXPECT_NE(err.find("max_range"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << "one line: " << err;
  EXPECT_EQ(run("validate /nonexistent.yaml").code, 2);
}

TEST_F(Cli, PolesAndScanAgree) {
  const Result poles = run("poles " + scenario_ + " --env test:2");
  ASSERT_EQ(poles.code, 0) << last_stderr();
  const auto pl = lines(poles.out);
  ASSERT_GT(pl.size(), 50u);
  EXPECT_EQ(pl[0], "pole,x,y");
  // Scan from 2 m beside pole 0, facing it.
  const auto f = amm::split(pl[1], ',');
  const double x = *amm::parse_double(f[1]), y = *amm::parse_double(f[2]);
  const std::string pose = amm::format_fixed(x - 2, 3) + "," + amm::format_fixed(y, 3) + ",0";
  const Result scan = run("scan " + scenario_ + " --env test:2 --pose " + pose);
  ASSERT_EQ(scan.code, 0) << last_stderr();
  const auto sl = lines(scan.out);
  ASSERT_EQ(sl.size(), 361u);
  EXPECT_EQ(sl[0], "ray,angle_deg,range,hit_x,hit_y,pole");
  const auto r0 = amm::split(sl[1], ',');
  EXPECT_EQ(r0[0], "0");
  EXPECT_EQ(r0[5], "0") << sl[1];
  EXPECT_NEAR(*amm::parse_double(r0[2]), 1.9, 1e-3);
  // Misses report the max range and the ray's end point.
  bool saw_miss = false;
  for (std::size_t i = 1; i < sl.size(); ++i) {
    const auto c = amm::split(sl[i], ',');
    if (c[5] == "-1") {
      saw_miss = true;
      EXPECT_EQ(c[2], "10.000000");
    }
  }
  EXPECT_TRUE(saw_miss);
  // source:K is the a-priori map: a training environment.
  EXPECT_EQ(run("poles " + scenario_ + " --env source:2").code, 0);
  EXPECT_EQ(run("poles " + scenario_ + " --env prototype --layout road").code, 0);
}

TEST_F(Cli, BadArgumentsExitTwoWithOneLine) {
  for (const std::string& args : {"poles " + scenario_ + " --env test:99", "poles " + scenario_ + " --env bogus",
                                  "scan " + scenario_ + " --pose 1,2", "scan " + scenario_ + " --pose a,b,c",
                                  "poles " + scenario_ + " --layout nope", "run " + scenario_ + " --set episode.steps=0",
                                  "run " + scenario_ + " --threads -1"}) {
    const Result r = run(args);
    EXPECT_EQ(r.code, 2) << args;
    const std::string err = last_stderr();
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << args << ": " << err;
  }
}

TEST_F(Cli, RunIsByteIdenticalForThreadCountsAndLeavesNoPartialOutput) {
  const std::string a = (dir_ / "a").string(), b = (dir_ / "b").string();
  ASSERT_EQ(run("run " + scenario_ + " --threads 1 --quiet --out " + a).code, 0) << last_stderr();
  ASSERT_EQ(run("--threads 2 run " + scenario_ + " --out " + b).code, 0) << last_stderr();
  const std::string ca = amm::read_file(a + "/curves.csv");
  EXPECT_EQ(ca, amm::read_file(b + "/curves.csv"));
  EXPECT_EQ(lines(ca).size(), 1u + 2 * 21);
  EXPECT_TRUE(fs::exists(a + "/summary.json"));
  EXPECT_TRUE(fs::exists(a + "/scenario.yaml"));
  // The resolved scenario runs again to the same curves.
  const std::string c = (dir_ / "c").string();
  ASSERT_EQ(run("run " + a + "/scenario.yaml --quiet --out " + c).code, 0) << last_stderr();
  EXPECT_EQ(ca, amm::read_file(c + "/curves.csv"));
  for (const auto& e : fs::recursive_directory_iterator(dir_)) {
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
  }
  // A failing run writes nothing.
  const std::string d = (dir_ / "d").string();
  EXPECT_EQ(run("run " + scenario_ + " --set layouts.0.count=0 --out " + d).code, 2);
  EXPECT_FALSE(fs::exists(d + "/curves.csv"));
}
