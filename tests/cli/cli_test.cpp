// End-to-end tests of the `amm` program (the binary is passed in AMM_BIN by CTest).
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>

#include "perception/local_map.h"
#include "learning/model.h"
#include "core/atomic_file.h"
#include "core/binary_io.h"
#include "core/cancel.h"
#include "core/text.h"
#include "experiment/experiment.h"
#include "config/method.h"
#include "config/scenario.h"
#include "core/def_check.h"
#include "learning/nnql.h"
#include "vpr/place_classes.h"
#include "sim/layout.h"

namespace fs = std::filesystem;

namespace {

struct Result {
  int code = -1;
  std::string out;
};

// Each test process has its own stderr file (ctest runs tests in parallel).
std::string stderr_path() {
  return (std::filesystem::temp_directory_path() / ("amm_cli_stderr_" + std::to_string(::getpid()))).string();
}

Result run(const std::string& args) {
  const char* bin = std::getenv("AMM_BIN");
  if (!bin) return {};
  const std::string cmd = std::string(bin) + " " + args + " 2>" + stderr_path();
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

std::string last_stderr() { return amm::read_file(stderr_path()); }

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
  void TearDown() override {
    fs::remove_all(dir_);
    fs::remove(stderr_path());
  }
  fs::path dir_;
  std::string scenario_;
};

// The amm program started in the background (stdout to /dev/null, stderr to the test's
// file), for tests that send it signals.
pid_t spawn(const std::string& args) {
  const std::string cmd = "exec " + std::string(std::getenv("AMM_BIN")) + " " + args + " >/dev/null 2>" + stderr_path();
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

// Exit status of `pid` within `seconds` (-1: killed by a signal, -2: still running, so killed).
int wait_exit(pid_t pid, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return -2;
}

// Waits until `pid` is the amm program (not the shell that starts it) and catches
// SIGINT (its handler is installed), at most `seconds`.
bool catches_sigint(pid_t pid, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/status");
    std::string line;
    bool amm = false;
    while (std::getline(in, line)) {
      if (line.rfind("Name:", 0) == 0) amm = amm::trim(std::string_view(line).substr(5)) == "amm";
      if (amm && line.rfind("SigCgt:", 0) == 0 && (std::stoull(line.substr(7), nullptr, 16) & (1ULL << (SIGINT - 1))))
        return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

bool is_fifo_path(const fs::path& p) { return fs::is_fifo(fs::symlink_status(p)); }

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  for (auto v : amm::split(s, '\n')) {
    if (!v.empty()) out.emplace_back(v);
  }
  return out;
}

// The hardening tests (docs/RELIABILITY.md): one per defect class.
using Hardening = Cli;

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
  ASSERT_EQ(run("run " + scenario_ + " --threads 1 --quiet --no-figures --out " + a).code, 0) << last_stderr();
  ASSERT_EQ(run("--threads 2 run " + scenario_ + " --out " + b).code, 0) << last_stderr();
  EXPECT_TRUE(fs::exists(b + "/fig5.png"));
  const std::string ca = amm::read_file(a + "/curves.csv");
  EXPECT_EQ(ca, amm::read_file(b + "/curves.csv"));
  EXPECT_EQ(lines(ca).size(), 1u + 2 * 21);
  EXPECT_TRUE(fs::exists(a + "/summary.json"));
  EXPECT_TRUE(fs::exists(a + "/scenario.yaml"));
  // The resolved scenario runs again to the same curves.
  const std::string c = (dir_ / "c").string();
  ASSERT_EQ(run("run " + a + "/scenario.yaml --quiet --no-figures --out " + c).code, 0) << last_stderr();
  EXPECT_EQ(ca, amm::read_file(c + "/curves.csv"));
  for (const auto& e : fs::recursive_directory_iterator(dir_)) {
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
  }
  // A failing run writes nothing.
  const std::string d = (dir_ / "d").string();
  EXPECT_EQ(run("run " + scenario_ + " --set layouts.0.count=0 --out " + d).code, 2);
  EXPECT_FALSE(fs::exists(d + "/curves.csv"));
}

TEST_F(Cli, DescribePrintsTheDocumentedJson) {
  const Result r = run("describe " + scenario_ + " --env prototype --pose 540,500,90 --ics axis+origin");
  ASSERT_EQ(r.code, 0) << last_stderr();
  EXPECT_EQ(r.out.rfind("{\"origin\":[", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("\"axis_deg\":"), std::string::npos);
  EXPECT_NE(r.out.find("\"landmarks\":"), std::string::npos);
  const auto code = r.out.find("\"code\":\"0x");
  ASSERT_NE(code, std::string::npos);
  EXPECT_EQ(r.out.find('"', code + 8) - (code + 8), 18u) << "0x and 16 hex digits: " << r.out;
  // none: the robot's own frame.
  const Result none = run("describe " + scenario_ + " --pose 540,500,90 --ics none");
  EXPECT_NE(none.out.find("\"origin\":[540.000000,500.000000],\"axis_deg\":90.000000"), std::string::npos) << none.out;
  EXPECT_EQ(run("describe " + scenario_ + " --pose 540,500,90 --ics sideways").code, 2);
}

TEST_F(Cli, LocalizeFindsAShiftedLocalMap) {
  const std::string map = (dir_ / "map.csv").string(), local = (dir_ / "local.csv").string();
  std::ofstream(map) << "x,y\n0,0\n4,1\n7,-2\n3,5\n-2,6\n9,4\n";
  // The same poles seen from a frame at (10, 20) turned by 90 degrees: local = R(-90)(p - t).
  std::ofstream lf(local);
  for (auto [x, y] : std::vector<std::pair<double, double>>{{0, 0}, {4, 1}, {7, -2}, {3, 5}, {-2, 6}}) {
    lf << (y - 20) << "," << -(x - 10) << "\n";
  }
  lf.close();
  const Result r = run("localize --map " + map + " --local " + local + " --top 3");
  ASSERT_EQ(r.code, 0) << last_stderr();
  const auto l = lines(r.out);
  ASSERT_GE(l.size(), 2u);
  EXPECT_EQ(l[0], "rank,x,y,theta_deg,score");
  const auto f = amm::split(l[1], ',');
  EXPECT_NEAR(*amm::parse_double(f[1]), 10, 0.01);
  EXPECT_NEAR(*amm::parse_double(f[2]), 20, 0.01);
  EXPECT_NEAR(*amm::parse_double(f[3]), 90, 0.1);
  EXPECT_NEAR(*amm::parse_double(f[4]), 1.0, 1e-9);
  EXPECT_EQ(run("localize --map /nonexistent.csv --local " + local).code, 2);
  std::ofstream(dir_ / "empty.csv") << "x,y\n";
  EXPECT_EQ(run("localize --map " + (dir_ / "empty.csv").string() + " --local " + local).code, 2);
}

TEST_F(Cli, TrainWritesAModelThatRunReusesAndADamagedOneIsRetrained) {
  const std::string models = (dir_ / "models").string();
  fs::create_directories(models);
  const std::string model = models + "/circular__lmd_code.ammmodel";
  ASSERT_EQ(run("train " + scenario_ + " --method lmd_code --out " + model + " -q").code, 0) << last_stderr();
  ASSERT_TRUE(fs::exists(model));
  EXPECT_EQ(run("train " + scenario_ + " --method random --out " + model).code, 2);
  const std::string set = " --set methods=[random,lmd_code] --set layouts=[circular]";
  const std::string a = (dir_ / "a").string(), b = (dir_ / "b").string();
  ASSERT_EQ(run("run " + scenario_ + set + " --models " + models + " --no-figures -q --out " + a).code, 0)
      << last_stderr();
  EXPECT_NE(amm::read_file(a + "/summary.json").find("\"reused\": true"), std::string::npos);
  // Damage the model: the run says so, retrains, and gets the same curves.
  std::string bytes = amm::read_file(model);
  bytes[bytes.size() / 2] ^= 0x5a;
  std::ofstream(model, std::ios::binary) << bytes;
  ASSERT_EQ(run("run " + scenario_ + set + " --models " + models + " --no-figures -q --out " + b).code, 0);
  EXPECT_NE(last_stderr().find("checksum mismatch"), std::string::npos) << last_stderr();
  EXPECT_EQ(amm::read_file(a + "/curves.csv"), amm::read_file(b + "/curves.csv"));
}

TEST_F(Cli, RenderWritesAFigureAndAVideo) {
  const std::string png = (dir_ / "ep.png").string(), video = (dir_ / "ep.mp4").string();
  const Result r = run("render " + scenario_ + " --episode test:1 --method random --steps 1,4,6,9 --png " + png +
                       " --video " + video + " --size 600x600");
  ASSERT_EQ(r.code, 0) << last_stderr();
  EXPECT_TRUE(fs::exists(png));
  EXPECT_TRUE(fs::exists(video) || fs::exists((dir_ / "ep.avi").string())) << last_stderr();
  EXPECT_EQ(run("render " + scenario_ + " --episode train:1 --png " + png).code, 2);
  EXPECT_EQ(run("render " + scenario_ + " --episode test:1").code, 2);  // nothing to write
}

// --trace writes one row per step 0..T whose poses chain by their moves and whose new
// poles add up to the detected count; a localized step reports a pose on the a-priori
// map within the success radius; with exact odometry the own pose is the true pose.
TEST_F(Cli, RenderWritesATrace) {
  const std::string trace = (dir_ / "ep.csv").string();
  ASSERT_EQ(run("render " + scenario_ + " --episode test:1 --method forward --trace " + trace).code, 0) << last_stderr();
  const std::string text = amm::read_file(trace);
  const std::vector<std::string_view> lines = amm::split(text, '\n');
  ASSERT_GE(lines.size(), 3u);
  EXPECT_EQ(lines[0],
            "step,x,y,heading_deg,move_x,move_y,new_poles,detected,localized,"
            "est_x,est_y,est_heading_deg,est_map,frame_x,frame_y,frame_heading_deg");
  int rows = 0, total = 0, localized = 0;
  double x = 0, y = 0;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    const std::vector<std::string_view> sv = amm::split(lines[i], ',');
    const std::vector<std::string> f(sv.begin(), sv.end());
    ASSERT_EQ(f.size(), 16u) << lines[i];
    EXPECT_EQ(std::stoi(f[0]), rows);
    const double px = std::stod(f[1]), py = std::stod(f[2]);
    if (rows > 0) {
      EXPECT_NEAR(px, x + std::stod(f[4]), 1e-5);
      EXPECT_NEAR(py, y + std::stod(f[5]), 1e-5);
    }
    x = px;
    y = py;
    total += std::stoi(f[6]);
    EXPECT_EQ(std::stoi(f[7]), total);
    EXPECT_TRUE(f[8] == "0" || f[8] == "1") << lines[i];
    const int map = std::stoi(f[12]);
    EXPECT_GE(map, -1);
    EXPECT_EQ(f[9].empty(), map < 0) << lines[i];
    if (f[8] == "1") {
      ++localized;
      EXPECT_EQ(map, 0) << lines[i];
      EXPECT_LT(std::hypot(std::stod(f[9]) - px, std::stod(f[10]) - py), 1.0) << lines[i];
    }
    EXPECT_NEAR(std::stod(f[13]), px, 1e-4) << lines[i];
    EXPECT_NEAR(std::stod(f[14]), py, 1e-4) << lines[i];
    ++rows;
  }
  EXPECT_GT(localized, 0);
  EXPECT_EQ(rows, 21);  // tiny.yaml: episode.steps 20
}

// ------------------------------------------------------------------------------------
// Hardening (docs/RELIABILITY.md): every input bounded, every output safe, every file
// checked, Ctrl-C everywhere. One test per defect class.

namespace {

std::string one_err() {
  const std::string err = last_stderr();
  return err;
}

void expect_one_line(const std::string& err, const std::string& what) {
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << what << ": " << err;
}

// Rewrites a model file's scenario hash (bytes 12..19), optionally patches bytes, and
// recomputes the checksum: a file whose envelope is valid and whose contents are not.
void forge_model(const std::string& path, std::uint64_t hash, std::size_t at = 0, const std::string& patch = "") {
  std::string b = amm::read_file(path);
  for (int i = 0; i < 8; ++i) b[12 + i] = static_cast<char>((hash >> (8 * i)) & 0xff);
  if (!patch.empty()) b.replace(at, patch.size(), patch);
  const std::uint64_t sum = amm::fnv1a64(std::string_view(b).substr(0, b.size() - 8));
  for (int i = 0; i < 8; ++i) b[b.size() - 8 + i] = static_cast<char>((sum >> (8 * i)) & 0xff);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << b;
}

}  // namespace

TEST_F(Hardening, UnboundedWorkIsRefused) {
  // In-range values whose product would take gigabytes: refused before anything runs,
  // naming the keys.
  Result r = run("validate " + scenario_ + " --set robot.orf.max_range=10000 --set local_map.free_resolution=0.01");
  EXPECT_EQ(r.code, 2);
  std::string err = one_err();
  EXPECT_NE(err.find("free_resolution"), std::string::npos) << err;
  EXPECT_NE(err.find("robot.orf.rays"), std::string::npos) << err;
  expect_one_line(err, "free space");
  r = run("validate " + scenario_ + " --set episode.steps=100000 --set domain_shift.test_environments=100000");
  EXPECT_EQ(r.code, 2);
  err = one_err();
  EXPECT_NE(err.find("episode steps"), std::string::npos) << err;
  // A dense local file (20,000 points in a 10 m square): refused before the pair table.
  const std::string map = (dir_ / "map.csv").string(), local = (dir_ / "dense.csv").string();
  std::ofstream(map) << "x,y\n0,0\n4,1\n7,-2\n3,5\n-2,6\n9,4\n";
  {
    std::ofstream f(local);
    for (int i = 0; i < 20000; ++i) f << (i % 141) * 0.0707 << "," << (i / 141) * 0.0707 << "\n";
  }
  EXPECT_EQ(wait_exit(spawn("localize --map " + map + " --local " + local), 60), 2);
  err = one_err();
  EXPECT_NE(err.find("pairs"), std::string::npos) << err;
  EXPECT_NE(err.find(local), std::string::npos) << err;
}

TEST_F(Hardening, ExtremeNumbersAreRefusedOrCarried) {
  for (const char* set : {"robot.odometry.translation_noise=1e18", "local_map.merge_radius=1e-300",
                                 "robot.odometry.rotation_noise_deg=1e300", "robot.orf.range_noise=1e300",
                                 "localization.ransac.inlier_radius=1e-300"}) {
    EXPECT_EQ(run("validate " + scenario_ + " --set " + set).code, 2) << set;
    expect_one_line(one_err(), set);
  }
  // The extremes that are allowed run (under the sanitizers: without a report).
  const Result r = run("run " + scenario_ + " --quiet --no-figures --out " + (dir_ / "x").string() +
                       " --set layouts=[circular] --set domain_shift.train_environments=2 --set domain_shift.test_environments=2"
                       " --set episode.steps=5 --set robot.odometry.translation_noise=10"
                       " --set robot.odometry.rotation_noise_deg=360 --set local_map.merge_radius=0.001");
  EXPECT_EQ(r.code, 0) << last_stderr();
  // The local map's integer cells saturate instead of overflowing, whatever the pose.
  amm::LocalMapDef tiny;
  tiny.merge_radius = 0.001;
  tiny.cluster_gap = 0.3;
  tiny.free_resolution = 0.01;
  tiny.pole_radius = 0.1;
  amm::LocalMap lm(tiny);
  amm::Scan scan;
  scan.resolution = 2 * M_PI / 8;
  scan.range.assign(8, 5.0);
  scan.pole.assign(8, -1);
  scan.pole[0] = 0;  // one hit: a landmark estimate, a merge cell
  scan.valid.assign(8, 1);
  scan.max_range = 5.0;
  for (double v : {1e18, -1e300, 1e300}) lm.add_scan(scan, amm::Pose2{{v, -v}, 0.3});
  EXPECT_GT(lm.free_space().count(), 0u);
  EXPECT_EQ(lm.landmarks().size(), 3u);
}

TEST_F(Hardening, UnboundedReadsAreRefused) {
  // A file layout that is a device: refused by validate (it said ok) and by the reader.
  const std::string yaml = (dir_ / "dev.yaml").string();
  std::ofstream(yaml) << "layouts: [{type: file, path: /dev/zero}]\n";
  EXPECT_EQ(run("validate " + yaml).code, 2);
  EXPECT_NE(one_err().find("not a regular file"), std::string::npos) << one_err();
  EXPECT_THROW(amm::read_file("/dev/zero"), amm::IoError);
  // A FIFO without a writer: refused at once, not waited on.
  const fs::path fifo = dir_ / "fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_THROW(amm::read_file(fifo.string()), amm::IoError);
  EXPECT_THROW(amm::load_model(fifo.string(), 0), amm::IoError);
  EXPECT_THROW(amm::read_pole_csv(fifo.string()), amm::IoError);
  EXPECT_EQ(run("localize --map " + fifo.string() + " --local " + fifo.string()).code, 2);
  EXPECT_EQ(run("validate " + fifo.string()).code, 2);
  EXPECT_NE(one_err().find("not a regular file"), std::string::npos) << one_err();
  // Caps by type.
  const std::string big = (dir_ / "big.csv").string();
  std::ofstream(big) << std::string(4096, '#') << "\n1,2\n";
  EXPECT_EQ(amm::read_file(big).size(), 4101u);
  EXPECT_THROW(amm::read_file(big, 4096), amm::IoError);
  EXPECT_EQ(amm::read_file(big, 4101).size(), 4101u);
}

TEST_F(Hardening, SpecialFilesAreNotReplaced) {
  // A FIFO without a reader: an error, and it stays a FIFO (it was renamed over).
  const fs::path fifo = dir_ / "out.fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_THROW(amm::write_file_atomic(fifo.string(), "x"), amm::IoError);
  EXPECT_TRUE(is_fifo_path(fifo));
  // A symlink to a character device: written through; the link and the device stay.
  const fs::path dev_link = dir_ / "null.png";
  fs::create_symlink("/dev/null", dev_link);
  amm::write_file_atomic(dev_link.string(), "png bytes");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dev_link)));
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  // A symlink to a regular file: the target is replaced, the link stays a link.
  const fs::path target = dir_ / "target.txt", link = dir_ / "link.txt";
  std::ofstream(target) << "old";
  fs::create_symlink(target, link);
  amm::write_file_atomic(link.string(), "new");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_EQ(amm::read_file(target.string()), "new");
  // A folder is refused; nothing is left behind.
  EXPECT_THROW(amm::write_file_atomic(dir_.string(), "x"), amm::IoError);
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos);
  // The CLI refuses a FIFO as a figure before it replays anything, and a video over a
  // device (the encoder's temporary file would be renamed over it).
  EXPECT_EQ(run("render " + scenario_ + " --method random --png " + fifo.string()).code, 2);
  EXPECT_EQ(run("render " + scenario_ + " --method random --trace " + fifo.string()).code, 2);
  EXPECT_TRUE(is_fifo_path(fifo));
  const fs::path vlink = dir_ / "v.mp4";
  fs::create_symlink("/dev/null", vlink);
  EXPECT_EQ(run("render " + scenario_ + " --method random --video " + vlink.string()).code, 2);
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(vlink)));
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
}

TEST_F(Hardening, ModelContentsAreValidated) {
  const std::string models = (dir_ / "models").string();
  fs::create_directories(models);
  const std::string model = models + "/circular__lmd_code.ammmodel";
  const std::string set = " --set methods=[lmd_code] --set layouts=[circular]";
  const amm::Scenario s = amm::load_scenario_file(scenario_, {"methods=[lmd_code]", "layouts=[circular]"});
  const std::uint64_t hash = amm::model_hash(s, s.layouts[0], "lmd_code");
  // Trained with 8 actions, its hash made this scenario's (24 actions): it used to
  // crash (use-after-free); now it is reported and retrained.
  ASSERT_EQ(run("train " + scenario_ + set + " --set actions.translation_steps=[10] --method lmd_code -q --out " +
                model).code, 0)
      << last_stderr();
  forge_model(model, hash);
  const std::string a = (dir_ / "a").string();
  Result r = run("run " + scenario_ + set + " --models " + models + " --no-figures -q --out " + a);
  EXPECT_EQ(r.code, 0) << last_stderr();
  EXPECT_NE(last_stderr().find("action memories"), std::string::npos) << last_stderr();
  // A right-sized model whose ICS mode disagrees with its method: not used.
  ASSERT_EQ(run("train " + scenario_ + set + " --method lmd_code -q --out " + model).code, 0) << last_stderr();
  const std::size_t ics_at = 20 + 4 + 8 + 4;  // after hash, method ("lmd_code"), state kind
  forge_model(model, hash, ics_at, std::string("\0\0\0\0", 4));
  r = run("run " + scenario_ + set + " --models " + models + " --no-figures -q --out " + (dir_ / "b").string());
  EXPECT_EQ(r.code, 0) << last_stderr();
  EXPECT_NE(last_stderr().find("ICS mode"), std::string::npos) << last_stderr();
  EXPECT_NE(amm::read_file((dir_ / "b").string() + "/summary.json").find("\"reused\": false"), std::string::npos);
  // NaN parameters and q values: refused even without an expectation.
  ASSERT_EQ(run("train " + scenario_ + set + " --method lmd_code -q --out " + model).code, 0) << last_stderr();
  const std::string good = amm::read_file(model);
  const double nan = std::nan("");
  std::string nan_bytes(8, '\0');
  std::memcpy(nan_bytes.data(), &nan, 8);
  forge_model(model, hash, ics_at + 4, nan_bytes);  // alpha
  EXPECT_THROW(amm::load_model(model, hash), amm::ModelError);
  std::ofstream(model, std::ios::binary | std::ios::trunc) << good;
  forge_model(model, hash, good.size() - 16, nan_bytes);  // the last q value
  EXPECT_THROW(amm::load_model(model, hash), amm::ModelError);
  std::ofstream(model, std::ios::binary | std::ios::trunc) << good;
  const amm::ModelExpectation expect = amm::model_expectation(s, "lmd_code");
  EXPECT_NO_THROW(amm::load_model(model, hash, &expect));
  amm::ModelExpectation other = expect;
  other.method = "lmd_rrt_axis_origin";
  EXPECT_THROW(amm::load_model(model, hash, &other), amm::ModelError);
}

TEST_F(Hardening, CsvColumnsAreReadByName) {
  // `amm poles` output (pole,x,y) goes into localize as it is, and into a file layout.
  const Result poles = run("poles " + scenario_ + " --env test:2");
  ASSERT_EQ(poles.code, 0) << last_stderr();
  const std::string map = (dir_ / "poles.csv").string(), local = (dir_ / "local.csv").string();
  std::ofstream(map) << poles.out;
  const auto pl = lines(poles.out);
  std::ofstream lf(local);
  lf << "pole,x,y\n";
  for (std::size_t i = 1; i <= 8; ++i) lf << pl[i] << "\n";  // the map's first poles, same frame
  lf.close();
  const Result r = run("localize --map " + map + " --local " + local + " --top 1");
  ASSERT_EQ(r.code, 0) << last_stderr();
  const std::string best = lines(r.out).at(1);
  const auto f = amm::split(best, ',');
  EXPECT_NEAR(*amm::parse_double(f[1]), 0, 1e-3) << r.out;
  EXPECT_NEAR(*amm::parse_double(f[2]), 0, 1e-3) << r.out;
  EXPECT_NEAR(*amm::parse_double(f[4]), 1.0, 1e-9) << r.out;
  const std::string yaml = (dir_ / "file.yaml").string();
  std::ofstream(yaml) << "layouts: [{type: file, path: poles.csv}]\n";
  const Result back = run("poles " + yaml);
  ASSERT_EQ(back.code, 0) << last_stderr();
  EXPECT_EQ(back.out, poles.out);
  // By name in any order; by position without a header; a header without x and y is an error.
  const amm::PoleMap yx = amm::parse_pole_csv("id,Y,X\n7,2,1\n", "t");
  ASSERT_EQ(yx.size(), 1u);
  EXPECT_EQ(yx.poles[0].x, 1.0f);
  EXPECT_EQ(yx.poles[0].y, 2.0f);
  EXPECT_EQ(amm::parse_pole_csv("3,4\n", "t").poles[0].x, 3.0f);
  EXPECT_THROW(amm::parse_pole_csv("a,b\n1,2\n", "t"), amm::LayoutError);
  try {
    amm::parse_pole_csv("pole,x,y\n0,1,2\n1,3\n", "m.csv");
    FAIL();
  } catch (const amm::LayoutError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("m.csv:3:1: ", 0), 0u) << e.what();
  }
}

TEST_F(Hardening, CoordinatesAreCarriedExactlyEnough) {
  // Poles are floats: coordinates beyond 1e5 m (float spacing 7.8 mm there) are refused,
  // as for generated layouts; within, a shifted map localizes with a perfect score.
  EXPECT_THROW(amm::parse_pole_csv("x,y\n100000.5,0\n", "t"), amm::LayoutError);
  EXPECT_THROW(amm::parse_pole_csv("5e6,0\n", "t"), amm::LayoutError);
  EXPECT_NO_THROW(amm::parse_pole_csv("-100000,100000\n", "t"));
  const std::string map = (dir_ / "map.csv").string(), local = (dir_ / "local.csv").string();
  const std::vector<std::pair<double, double>> pts{{0, 0}, {4, 1}, {7, -2}, {3, 5}, {-2, 6}, {9, 4}, {1.3, -4.1}};
  const double shift = 99990;
  {
    std::ofstream mf(map), lf(local);
    mf << "x,y\n";
    lf << "x,y\n";
    for (auto [x, y] : pts) {
      mf << amm::format_fixed(x + shift, 6) << "," << amm::format_fixed(y - shift, 6) << "\n";
      lf << x << "," << y << "\n";
    }
  }
  const Result r = run("localize --map " + map + " --local " + local + " --top 1");
  ASSERT_EQ(r.code, 0) << last_stderr();
  const std::string best = lines(r.out).at(1);
  const auto f = amm::split(best, ',');
  EXPECT_NEAR(*amm::parse_double(f[1]), shift, 0.01) << r.out;
  EXPECT_NEAR(*amm::parse_double(f[2]), -shift, 0.01) << r.out;
  EXPECT_EQ(f[4], "1.000000") << r.out;
  std::ofstream(map) << "x,y\n5000000,0\n5000004,1\n";
  EXPECT_EQ(run("localize --map " + map + " --local " + local).code, 2);
  EXPECT_NE(one_err().find(map + ":2:1: "), std::string::npos) << one_err();
}

TEST_F(Hardening, CtrlCStopsEveryCommand) {
  // A second Ctrl-C removes the registered temporary files before it exits.
  const fs::path tmp = dir_ / "half.tmp-1.mp4";
  std::ofstream(tmp) << "half";
  const pid_t pid = fork();
  if (pid == 0) {
    amm::install_interrupt_handler();
    const amm::TempFileGuard guard(tmp.string());
    raise(SIGINT);
    raise(SIGINT);
    _exit(0);
  }
  EXPECT_EQ(wait_exit(pid, 10), 130);
  EXPECT_FALSE(fs::exists(tmp));
  // describe and localize stop at the first Ctrl-C (a million poles take seconds).
  const std::string slow = " --set layouts.0.count=1000000 --set layouts.0.radius=20000";
  for (const std::string& args : {"describe " + scenario_ + slow + " --pose 0,0,0",
                                  "poles " + scenario_ + slow}) {
    const pid_t p = spawn(args);
    EXPECT_TRUE(catches_sigint(p, 30)) << args;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    kill(p, SIGINT);
    EXPECT_EQ(wait_exit(p, 5), 130) << args << ": " << last_stderr();
  }
  // The figures phase of a run stops too, and leaves no temporary file.
  const std::string out = (dir_ / "fig").string();
  const pid_t p = spawn("run " + scenario_ + " -q --out " + out +
                        " --set output.episodes=6 --set episode.steps=60 --set methods=[random]");
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(out + "/fig5.png") && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(fs::exists(out + "/fig5.png"));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(p, SIGINT);
  EXPECT_EQ(wait_exit(p, 20), 130) << last_stderr();
  for (const auto& e : fs::recursive_directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST_F(Hardening, ErrorLinesAreOneSafeLine) {
  EXPECT_EQ(amm::one_line("a\x1b[31mb\n\xff\xc3\xa9"), "a\\x1b[31mb\\x0a\\xff\xc3\xa9");
  EXPECT_LE(amm::one_line(std::string(2 << 20, 'x')).size(), 1003u);
  Result r = run("poles " + scenario_ + " --env \"$(printf '\\033[2Jbad\\377')\"");
  EXPECT_EQ(r.code, 2);
  std::string err = one_err();
  expect_one_line(err, "--env");
  EXPECT_EQ(err.find('\x1b'), std::string::npos) << err;
  EXPECT_EQ(err.find('\xff'), std::string::npos) << err;
  // A 2 MB line in a CSV is cut, not echoed.
  const std::string map = (dir_ / "long.csv").string();
  std::ofstream(map) << "x,y\n1," << std::string(2 << 20, 'z') << "\x07\n";
  r = run("localize --map " + map + " --local " + map);
  EXPECT_EQ(r.code, 2);
  err = one_err();
  expect_one_line(err, "long line");
  EXPECT_LT(err.size(), 2000u);
  EXPECT_EQ(err.find('\x07'), std::string::npos);
}

TEST_F(Hardening, OutputsAndArgumentsAreCheckedBeforeWork) {
  const std::string png = (dir_ / "ep.png").string();
  // A step past T (it was dropped silently, or exit 1 after the replay).
  EXPECT_EQ(run("render " + scenario_ + " --method random --steps 1,999 --png " + png).code, 2);
  EXPECT_NE(one_err().find("--steps"), std::string::npos) << one_err();
  EXPECT_FALSE(fs::exists(png));
  // --episode errors name --episode.
  EXPECT_EQ(run("render " + scenario_ + " --method random --episode test:99 --png " + png).code, 2);
  EXPECT_NE(one_err().find("--episode"), std::string::npos) << one_err();
  // Bad output paths are refused before any training: with a scenario whose training
  // would take hours, each refusal comes within a minute (startup on a loaded machine).
  const std::string file = (dir_ / "plain").string();
  std::ofstream(file) << "x";
  const std::string slow = scenario_ + " --set layouts=[circular] --set methods=[lmd_code]"
                           " --set domain_shift.train_environments=50000"
                           " --set episode.steps=900";
  for (const std::string& args : {"run " + slow + " --out " + file, "run " + slow + " --out " + file + "/sub",
                                  "train " + slow + " --method lmd_code --out " + (dir_ / "no/such/m").string(),
                                  "render " + slow + " --method lmd_code --png " + (dir_ / "no/x.png").string(),
                                  "render " + slow + " --method lmd_code --video " + (dir_ / "no/x.mp4").string(),
                                  "render " + slow + " --method lmd_code --trace " + (dir_ / "no/x.csv").string(),
                                  "render " + slow + " --method lmd_code --trace " + dir_.string()}) {
    EXPECT_EQ(wait_exit(spawn(args), 60), 2) << args;
    expect_one_line(one_err(), args);
  }
  // --models must be a folder.
  EXPECT_EQ(run("run " + scenario_ + " --models " + file + " --out " + (dir_ / "o").string()).code, 2);
  EXPECT_NE(one_err().find("--models"), std::string::npos) << one_err();
  EXPECT_EQ(run("run " + scenario_ + " --models " + (dir_ / "missing").string()).code, 2);
}

// ------------------------------------------------------------------------------------
// Hardening, round 3 (issue 26; docs/RELIABILITY.md, "Defect classes and their tests").

namespace {

// Replaces a stage file's body (its lines after the header) by `edit(body)` and
// recomputes the body checksum: a stage whose envelope is valid and whose contents are not.
void forge_stage(const std::string& path, const std::function<std::string(std::string)>& edit) {
  const std::string text = amm::read_file(path);
  const std::size_t eol = text.find('\n');
  std::string header = text.substr(0, eol);
  const std::string body = edit(text.substr(eol + 1));
  header = header.substr(0, header.find(" body=")) + " body=" + amm::hex(amm::fnv1a64(body));
  std::ofstream(path, std::ios::binary | std::ios::trunc) << header << "\n" << body;
}

std::string without_seconds(std::string json) {
  std::string out;
  for (auto line : amm::split(json, '\n'))
    if (line.find("seconds") == std::string::npos) out += std::string(line) + "\n";
  return out;
}

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

}  // namespace

TEST_F(Hardening, LayoutExtentsAreChecked) {
  // Each key in range, the circle not: refused at the layout's keys (it used to place
  // poles near x = 2e5 with exit status 0).
  const std::string yaml = (dir_ / "c.yaml").string();
  std::ofstream(yaml) << "layouts:\n  - {type: circular, center: [99999, -99999], radius: 100000}\n";
  EXPECT_EQ(run("validate " + yaml).code, 2);
  EXPECT_NE(one_err().find(yaml + ":2:"), std::string::npos) << one_err();
  EXPECT_NE(one_err().find("radius"), std::string::npos) << one_err();
  amm::LayoutDef d;
  d.type = amm::LayoutType::Circular;
  d.center = {99999, -99999};
  d.radius = 100000;
  EXPECT_THROW(d.validate(), amm::InputError);
  d.radius = 1;
  EXPECT_NO_THROW(d.validate());
  // At the limit exactly it runs, and no pole (appeared ones included) lies beyond it.
  std::ofstream(yaml) << "layouts:\n  - {type: circular, center: [99950, 0], radius: 50, count: 40}\n"
                         "domain_shift: {train_environments: 3, test_environments: 2, appearance_probability: 1}\n";
  ASSERT_EQ(run("validate " + yaml).code, 0) << last_stderr();
  for (const char* env : {"prototype", "train:0", "train:2", "test:1"}) {
    const Result r = run("poles " + yaml + " --env " + env);
    ASSERT_EQ(r.code, 0) << last_stderr();
    for (const std::string& l : lines(r.out)) {
      const auto f = amm::split(l, ',');
      if (f[0] == "pole") continue;
      EXPECT_LE(std::fabs(*amm::parse_double(f[1])), 100000.0) << env << ": " << l;
      EXPECT_LE(std::fabs(*amm::parse_double(f[2])), 100000.0) << env << ": " << l;
    }
  }
}

TEST_F(Hardening, NulBytesInPathsAreRefused) {
  std::ofstream(dir_ / "map.csv") << "x,y\n0,0\n4,1\n7,-2\n";
  const std::string yaml = (dir_ / "n.yaml").string();
  std::ofstream(yaml) << "layouts: [{type: file, path: \"map.csv\\0junk\"}]\n";
  EXPECT_EQ(run("validate " + yaml).code, 2);  // it read map.csv
  EXPECT_NE(one_err().find(yaml + ":1:30: "), std::string::npos) << one_err();
  EXPECT_NE(one_err().find("NUL"), std::string::npos) << one_err();
  // output.dir with a NUL: refused before anything is created (out/x was).
  const std::string x = (dir_ / "x").string();
  EXPECT_EQ(run("run " + scenario_ + " -q --no-figures --set methods=[random] --set 'output.dir=\"" + x + "\\0y\"'").code,
            2);
  EXPECT_NE(one_err().find("output.dir"), std::string::npos) << one_err();
  EXPECT_FALSE(fs::exists(x));
  // The file functions refuse one too.
  const std::string nul = (dir_ / "a").string() + std::string(1, '\0') + "b";
  EXPECT_THROW(amm::write_file_atomic(nul, "x"), amm::IoError);
  EXPECT_FALSE(fs::exists(dir_ / "a"));
  std::ofstream(dir_ / "a") << "x";
  EXPECT_THROW(amm::read_file(nul), amm::IoError);
  EXPECT_THROW(amm::check_output_path(nul), amm::IoError);
}

TEST_F(Hardening, BudgetsCountReplicates) {
  // 1,000 replicates of a run of about 1.1e6 steps: 1.1e9 steps, refused (it said ok).
  for (const std::string& cmd : {"validate " + scenario_ + " --set seeds=1000 --set episode.steps=100000",
                                 "run " + scenario_ + " --seeds 1000 --set episode.steps=100000 --out " + (dir_ / "b").string()}) {
    EXPECT_EQ(wait_exit(spawn(cmd), 60), 2) << cmd;  // (the run used to start)
    EXPECT_NE(one_err().find("seeds *"), std::string::npos) << one_err();
    expect_one_line(one_err(), cmd);
  }
  EXPECT_FALSE(fs::exists(dir_ / "b"));
  EXPECT_EQ(run("validate " + scenario_ + " --set seeds=1 --set episode.steps=100000").code, 0) << last_stderr();
}

TEST_F(Hardening, ModelContentsMatchTheScenario) {
  // Models with a valid checksum and hash whose contents the scenario rules out.
  const amm::Scenario s = amm::load_scenario_file(scenario_, {"vpr.classes=10", "layouts=[circular]"});
  const std::string method = "lmd_rrt_axis_origin";
  const amm::ModelExpectation e = amm::model_expectation(s, method);
  ASSERT_EQ(e.vpr.classes, 10);
  ASSERT_EQ(e.rrf.top, 10);
  const auto codes = [](int k) {
    amm::PlaceClasses pc;
    for (int c = 0; c < k; ++c) pc.codes.push_back(static_cast<std::uint64_t>(c + 1) * 0x9e3779b97f4a7c15ULL);
    return pc;
  };
  // classes: the place classes; rrfs: extra RRF states stored as they are.
  const auto model = [&](amm::PlaceClasses pc, const std::vector<amm::Rrf>& rrfs) {
    amm::NnqlModel m;
    m.method = method;
    m.ics = e.ics;
    m.recognizer = std::make_unique<amm::KMeansPlaceRecognizer>(std::move(pc));
    m.planner = std::make_unique<amm::NnqlPlanner>(method, e.nnql, e.kind, e.actions, m.recognizer.get(), e.rrf);
    for (int i = 0; i < 5; ++i) m.planner->memory().action(i).insert(m.planner->state_of(77u * i + 1), 0.5);
    for (const amm::Rrf& r : rrfs) {
      amm::NnqlState st;
      st.rrf = r;
      m.planner->memory().action(0).insert(st, 1.0);
    }
    return amm::serialize_model(m, 99);
  };
  const auto refused = [&](const std::string& bytes, const amm::ModelExpectation& ex) -> std::string {
    try {
      amm::deserialize_model(bytes, "m", 99, &ex);
    } catch (const amm::ModelError& err) {
      return err.what();
    }
    return "";
  };
  EXPECT_EQ(refused(model(codes(10), {}), e), "");  // the right shape loads
  amm::PlaceClasses faiss;
  faiss.engine = amm::PlaceEngine::Faiss;
  faiss.centres.assign(10 * 64, 0.5f);
  EXPECT_NE(refused(model(faiss, {}), e).find("faiss"), std::string::npos);  // k-majority scenario
  amm::ModelExpectation ef = e;
  ef.vpr.engine = amm::PlaceEngine::Faiss;
  EXPECT_EQ(refused(model(faiss, {}), ef), "");
  faiss.centres[5] = 3.4e38f;
  faiss.centres[6] = -3.4e38f;
  EXPECT_NE(refused(model(faiss, {}), ef).find("centre"), std::string::npos);
  EXPECT_NE(refused(model(codes(5000), {}), e).find("vpr.classes"), std::string::npos);
  amm::Rrf deep;  // ranks up to 40 where rrf.top is 10
  for (int c = 0; c < 4; ++c) deep.entries.push_back({c, 37 + c});
  EXPECT_NE(refused(model(codes(10), {deep}), e).find("RRF"), std::string::npos);
  amm::Rrf ones;  // every rank 1
  for (int c = 0; c < 10; ++c) ones.entries.push_back({c, 1});
  EXPECT_NE(refused(model(codes(10), {ones}), e).find("rank 1 twice"), std::string::npos);
  amm::Rrf wide;  // 11 entries where rrf.top is 10
  for (int c = 0; c < 10; ++c) wide.entries.push_back({c, c + 1});
  EXPECT_EQ(refused(model(codes(10), {wide}), e), "");
  wide.entries.push_back({10, 11});
  EXPECT_NE(refused(model(codes(10), {wide}), e).find("entries"), std::string::npos);
  // More items than training steps (at most one a step).
  amm::ModelExpectation few = e;
  few.max_items = 3;
  EXPECT_NE(refused(model(codes(10), {}), few).find("items"), std::string::npos);
  // End to end: a faiss model in the models folder is reported and retrained.
  const std::string models = (dir_ / "models").string();
  fs::create_directories(models);
  faiss.centres[5] = faiss.centres[6] = 0.5f;
  const std::string path = models + "/circular__" + method + ".ammmodel";
  std::ofstream(path, std::ios::binary) << model(faiss, {});
  forge_model(path, amm::model_hash(s, s.layouts[0], method));  // this scenario's hash, a valid checksum
  const std::string out = (dir_ / "o").string();
  const Result r = run("run " + scenario_ + " --set vpr.classes=10 --set layouts=[circular] --set methods=[" + method +
                       "] --models " + models + " --no-figures -q --out " + out);
  EXPECT_EQ(r.code, 0) << last_stderr();
  EXPECT_NE(last_stderr().find("not reusing"), std::string::npos) << last_stderr();
  EXPECT_NE(last_stderr().find("faiss"), std::string::npos) << last_stderr();
  EXPECT_NE(amm::read_file(out + "/summary.json").find("\"reused\": false"), std::string::npos);
}

TEST_F(Hardening, StagesMatchTheScenario) {
  const std::string out = (dir_ / "s").string();
  const std::string args = "run " + scenario_ + " --set layouts=[circular] --set methods=[random,lmd_code] --no-figures -q --out " + out;
  ASSERT_EQ(run(args).code, 0) << last_stderr();
  const std::string stage = out + "/stages/circular__seed5.test.csv";
  const std::string good = amm::read_file(stage), summary = without_seconds(amm::read_file(out + "/summary.json"));
  // An episode of 0 poles (and nothing detected): it was reused.
  forge_stage(stage, [](std::string body) {
    const std::size_t at = body.find("\nrandom,0,") + 10;
    const std::size_t end = body.find('\n', at);
    const auto f = amm::split(std::string_view(body).substr(at, end - at), ',');
    std::string zeros;
    for (std::size_t t = 0; t < amm::split(f[1], ' ').size(); ++t) zeros += t ? " 0" : "0";
    std::string rest;  // the localized flags and the per-step errors, as they were
    for (std::size_t i = 2; i < f.size(); ++i) rest += "," + std::string(f[i]);
    return body.substr(0, at) + "0," + zeros + rest + body.substr(end);
  });
  ASSERT_EQ(run(args).code, 0) << last_stderr();
  EXPECT_NE(last_stderr().find("not reusing " + stage), std::string::npos) << last_stderr();
  EXPECT_NE(last_stderr().find("0 poles"), std::string::npos) << last_stderr();
  EXPECT_EQ(amm::read_file(stage), good);
  EXPECT_EQ(without_seconds(amm::read_file(out + "/summary.json")), summary);
  // model_items 2^63-1 (it reached summary.json), and a model for an unlearned method.
  for (const std::string& line : {std::string("model,lmd_code,9223372036854775807,"), std::string("model,random,5,")}) {
    forge_stage(stage, [&](std::string body) {
      const std::string name = line.substr(0, line.find(',', 6) + 1);
      const std::size_t at = body.find(name);
      const std::size_t end = body.find(',', at + line.size());
      return body.substr(0, at) + line + body.substr(end + 1);
    });
    ASSERT_EQ(run(args).code, 0) << last_stderr();
    EXPECT_NE(last_stderr().find("not reusing " + stage), std::string::npos) << line << ": " << last_stderr();
    EXPECT_EQ(amm::read_file(stage), good) << line;
    EXPECT_EQ(without_seconds(amm::read_file(out + "/summary.json")), summary) << line;
  }
  // The unchanged stage is reused without a word.
  ASSERT_EQ(run(args).code, 0) << last_stderr();
  EXPECT_EQ(last_stderr().find("not reusing"), std::string::npos) << last_stderr();
}

TEST_F(Hardening, WideNumbersPrintInFull) {
  // A 64-byte buffer cut them (1e100 printed as about 1e62).
  EXPECT_EQ(amm::format_fixed(1e100, 0), "10000000000000000159028911097599180468360808563945281389781327557747838772170381060813469985856815104");
  EXPECT_EQ(amm::format_fixed(-1e300).size(), 1u + 301u + 7u);
  EXPECT_EQ(amm::format_fixed(-0.0000001), "0.000000");
  // The CLI's poses keep the coordinate limit of every layout (docs/RELIABILITY.md).
  EXPECT_EQ(run("describe " + scenario_ + " --pose 1e100,1e100,0").code, 2);
  EXPECT_NE(one_err().find("--pose"), std::string::npos) << one_err();
  EXPECT_EQ(run("scan " + scenario_ + " --pose 0,-100001,0").code, 2);
  EXPECT_EQ(run("describe " + scenario_ + " --pose 99000,-100000,1e6").code, 0) << last_stderr();
}

TEST_F(Hardening, LongFileNamesCanBeWritten) {
  // Names of 246-255 bytes are legal; the temporary name used to add ".tmp-<pid>" and
  // fail with "File name too long" after the work.
  for (std::size_t len : {246u, 251u, 255u}) {
    const fs::path p = dir_ / (std::string(len - 4, 'n') + ".csv");
    amm::write_file_atomic(p.string(), "a");
    amm::write_file_atomic(p.string(), "b");  // and replaced
    EXPECT_EQ(amm::read_file(p.string()), "b");
    EXPECT_LE(fs::path(amm::temp_path_for(p.string())).filename().string().size(), 255u);
    EXPECT_LE(fs::path(amm::temp_path_for(p.string(), "mp4")).filename().string().size(), 255u);
  }
  // Two long names with the same prefix get different temporary names.
  EXPECT_NE(amm::temp_path_for((dir_ / (std::string(250, 'n') + "a")).string()),
            amm::temp_path_for((dir_ / (std::string(250, 'n') + "b")).string()));
  const std::string png = (dir_ / (std::string(251, 'p') + ".png")).string();
  const std::string model = (dir_ / (std::string(246, 'm') + ".ammmodel")).string();
  EXPECT_EQ(run("render " + scenario_ + " --method random --png " + png + " -q").code, 0) << last_stderr();
  EXPECT_TRUE(fs::is_regular_file(png));
  EXPECT_EQ(run("train " + scenario_ + " --method lmd_code --out " + model + " -q").code, 0) << last_stderr();
  EXPECT_TRUE(fs::is_regular_file(model));
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos);
}

TEST_F(Hardening, TargetPermissionsAreKept) {
  // A write-protected target keeps its mode (it became 0644), as cp keeps it.
  const fs::path ro = dir_ / "ro.csv";
  std::ofstream(ro) << "old";
  ASSERT_EQ(::chmod(ro.c_str(), 0444), 0);
  if (::geteuid() == 0) {
    amm::write_file_atomic(ro.string(), "new");
    EXPECT_EQ(amm::read_file(ro.string()), "new");
    struct stat st {};
    ASSERT_EQ(::stat(ro.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 07777, 0444u);
    // Another user's file keeps its owner and group (it became root's).
    const fs::path theirs = dir_ / "theirs.csv";
    std::ofstream(theirs) << "old";
    ASSERT_EQ(::chown(theirs.c_str(), 65534, 65534), 0);
    ASSERT_EQ(::chmod(theirs.c_str(), 0640), 0);
    ASSERT_EQ(run("render " + scenario_ + " --method random -q --trace " + theirs.string()).code, 0) << last_stderr();
    ASSERT_EQ(::stat(theirs.c_str(), &st), 0);
    EXPECT_EQ(st.st_uid, 65534u);
    EXPECT_EQ(st.st_gid, 65534u);
    EXPECT_EQ(st.st_mode & 07777, 0640u);
    EXPECT_NE(amm::read_file(theirs.string()).find("step,x,y"), std::string::npos);
    // A user who may not keep them is refused, before any work, and nothing changes:
    // a root-owned file in a folder anyone may write, and the user's own 0444 file.
    ASSERT_EQ(::chmod(dir_.c_str(), 0777), 0);
    const fs::path mine = dir_ / "mine.csv";
    std::ofstream(mine) << "mine";
    ASSERT_EQ(::chown(mine.c_str(), 65534, 65534), 0);
    ASSERT_EQ(::chmod(mine.c_str(), 0444), 0);
    std::ofstream(dir_ / "root.csv") << "root";
    const pid_t pid = fork();
    if (pid == 0) {
      if (::setgid(65534) != 0 || ::setuid(65534) != 0) _exit(3);
      int refused = 0;
      for (const char* f : {"root.csv", "mine.csv"}) {
        try {
          amm::check_output_path((dir_ / f).string());
        } catch (const amm::IoError&) {
          ++refused;
        }
        try {
          amm::write_file_atomic((dir_ / f).string(), "x");
        } catch (const amm::IoError&) {
          ++refused;
        }
      }
      _exit(refused == 4 ? 0 : 1);
    }
    EXPECT_EQ(wait_exit(pid, 30), 0);
    EXPECT_EQ(amm::read_file((dir_ / "root.csv").string()), "root");
    EXPECT_EQ(amm::read_file(mine.string()), "mine");
    ASSERT_EQ(::stat((dir_ / "root.csv").c_str(), &st), 0);
    EXPECT_EQ(st.st_uid, 0u);
  } else {
    EXPECT_THROW(amm::write_file_atomic(ro.string(), "new"), amm::IoError);
    EXPECT_EQ(amm::read_file(ro.string()), "old");
    EXPECT_EQ(run("render " + scenario_ + " --method random -q --trace " + ro.string()).code, 2);
  }
}

TEST_F(Hardening, ModelHeadersAreReadFirst) {
  // A 3.9 GB junk file (sparse) where a model should be: reported from its first bytes,
  // never read whole (under a 4 GB address limit that was "out of memory", exit 1).
  const fs::path junk = dir_ / "junk.ammmodel";
  {
    std::ofstream(junk) << "JUNKJUNKJUNKJUNKJUNKJUNK";
  }
  fs::resize_file(junk, std::uintmax_t{3900} << 20);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    amm::load_model(junk.string(), 1);
    ADD_FAILURE() << "loaded";
  } catch (const amm::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("bad magic"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  if (!kSanitized) {  // the sanitizers reserve terabytes of address space themselves
    const pid_t pid = fork();
    if (pid == 0) {
      // What the process has mapped now and 2 GiB more: less than the file.
      std::size_t pages = 0;
      std::ifstream("/proc/self/statm") >> pages;
      const rlim_t cap = static_cast<rlim_t>(pages) * static_cast<rlim_t>(::sysconf(_SC_PAGESIZE)) + (rlim_t{2} << 30);
      const rlimit lim{cap, cap};
      if (::setrlimit(RLIMIT_AS, &lim) != 0) _exit(3);
      try {
        amm::load_model(junk.string(), 1);
      } catch (const amm::ModelError&) {
        _exit(0);
      } catch (...) {
        _exit(1);
      }
      _exit(2);
    }
    EXPECT_EQ(wait_exit(pid, 60), 0);
  }
  // A right header on a file larger than any model of the scenario: refused from its
  // size, before it is read.
  const amm::Scenario s = amm::load_scenario_file(scenario_, {"methods=[lmd_code]", "layouts=[circular]"});
  const std::uint64_t hash = amm::model_hash(s, s.layouts[0], "lmd_code");
  const std::string model = (dir_ / "m.ammmodel").string();
  ASSERT_EQ(run("train " + scenario_ + " --set methods=[lmd_code] --set layouts=[circular] --method lmd_code -q --out " +
                model).code, 0) << last_stderr();
  const amm::ModelExpectation e = amm::model_expectation(s, "lmd_code");
  EXPECT_NO_THROW(amm::load_model(model, hash, &e));
  fs::resize_file(model, std::uintmax_t{3900} << 20);
  try {
    amm::load_model(model, hash, &e);
    ADD_FAILURE() << "loaded";
  } catch (const amm::ModelError& err) {
    EXPECT_NE(std::string(err.what()).find("more than a model of this scenario can have"), std::string::npos) << err.what();
  }
  // Through the runner: reported and retrained.
  const std::string models = (dir_ / "models").string();
  fs::create_directories(models);
  fs::rename(model, models + "/circular__lmd_code.ammmodel");
  const Result r = run("run " + scenario_ + " --set methods=[lmd_code] --set layouts=[circular] --models " + models +
                       " --no-figures -q --out " + (dir_ / "o").string());
  EXPECT_EQ(r.code, 0) << last_stderr();
  EXPECT_NE(last_stderr().find("not reusing"), std::string::npos) << last_stderr();
}

TEST_F(Hardening, SilentClampsAreRefused) {
  // dummy_maps above the other training environments, early_steps above steps: refused
  // at the key (they were lowered in silence).
  Result r = run("validate " + scenario_ + " --set localization.dummy_maps=10");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(one_err().find("--set localization.dummy_maps=10: "), std::string::npos) << one_err();
  EXPECT_NE(one_err().find("train_environments - 1 (9)"), std::string::npos) << one_err();
  EXPECT_EQ(run("validate " + scenario_ + " --set localization.dummy_maps=9").code, 0) << last_stderr();
  const std::string yaml = (dir_ / "e.yaml").string();
  std::ofstream(yaml) << "layouts: [circular]\nepisode: {steps: 20}\noutput:\n  early_steps: 21\n";
  EXPECT_EQ(run("validate " + yaml).code, 2);
  EXPECT_NE(one_err().find(yaml + ":4:16: "), std::string::npos) << one_err();
  // The default (2) is lowered to what there is, and the resolved scenario says so.
  const amm::Scenario s = amm::load_scenario_file(scenario_, {"domain_shift.train_environments=2"});
  EXPECT_EQ(s.localization.dummy_maps, 1);
  EXPECT_NO_THROW(amm::load_scenario_text(amm::to_yaml(s), "resolved"));
}

TEST_F(Hardening, RunOutputsAreCheckedBeforeWork) {
  // Inside --out: a folder where curves.csv goes, a FIFO where summary.json goes, a file
  // where models/ goes; a --png FIFO without a reader. Each used to fail after the work.
  const std::string slow = scenario_ + " --set layouts=[circular] --set methods=[lmd_code]"
                           " --set domain_shift.train_environments=50000 --set episode.steps=900";
  const fs::path a = dir_ / "a", b = dir_ / "b", c = dir_ / "c";
  fs::create_directories(a / "curves.csv");
  fs::create_directories(b);
  ASSERT_EQ(mkfifo((b / "summary.json").c_str(), 0600), 0);
  fs::create_directories(c);
  std::ofstream(c / "models") << "x";
  const fs::path fifo = dir_ / "f.png";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& args : {"run " + slow + " --out " + a.string(), "run " + slow + " --out " + b.string(),
                                  "run " + slow + " --out " + c.string(),
                                  "render " + slow + " --method lmd_code --png " + fifo.string(),
                                  "render " + slow + " --method lmd_code --video " + (dir_ / "v.mkv").string()}) {
    EXPECT_EQ(wait_exit(spawn(args), 60), 2) << args;
    expect_one_line(one_err(), args);
  }
  EXPECT_TRUE(is_fifo_path(b / "summary.json"));
  // Temporary files of a killed run are removed when the next run starts; a live
  // process's are not.
  const fs::path out = dir_ / "r";
  fs::create_directories(out / "stages");
  const fs::path dead = out / "stages" / "circular__seed5.test.csv.tmp-999999999";
  const fs::path dead_video = out / "ep.tmp-999999999.mp4";
  const fs::path live = out / ("curves.csv.tmp-" + std::to_string(::getpid()));
  for (const fs::path& p : {dead, dead_video, live}) std::ofstream(p) << "half";
  ASSERT_EQ(run("run " + scenario_ + " --set layouts=[circular] --set methods=[random] -q --no-figures --out " +
                out.string()).code, 0) << last_stderr();
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_FALSE(fs::exists(dead_video));
  EXPECT_TRUE(fs::exists(live));
}

TEST_F(Hardening, CommandLineSaysWhatIsWrong) {
  // An unknown subcommand is named (it was "A subcommand is required").
  EXPECT_EQ(run("runn " + scenario_).code, 2);
  EXPECT_NE(one_err().find("'runn'"), std::string::npos) << one_err();
  EXPECT_NE(one_err().find("did you mean 'run'"), std::string::npos) << one_err();
  // --seeds errors name --seeds (they named --set seeds=abc).
  EXPECT_EQ(run("run " + scenario_ + " --seeds abc").code, 2);
  EXPECT_EQ(one_err().rfind("amm: --seeds: ", 0), 0u) << one_err();
  EXPECT_EQ(run("sweep x.yaml --seeds 0").code, 2);
  EXPECT_EQ(one_err().rfind("amm: --seeds: ", 0), 0u) << one_err();
  // A UTF-8 byte order mark: the CSV reader skips it as the YAML reader does.
  const amm::PoleMap m = amm::parse_pole_csv("\xEF\xBB\xBFx,y\n1,2\n3,4\n", "bom.csv");
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m.poles[0].x, 1.0f);
  const std::string yaml = (dir_ / "bom.yaml").string();
  std::ofstream(yaml) << "\xEF\xBB\xBFlayouts: [{type: file, path: bom.csv}]\n";
  std::ofstream(dir_ / "bom.csv") << "\xEF\xBB\xBFpole,x,y\n0,1,2\n1,3,4\n2,5,-1\n";
  EXPECT_EQ(run("validate " + yaml).code, 0) << last_stderr();
  const Result p = run("poles " + yaml);
  ASSERT_EQ(p.code, 0) << last_stderr();
  EXPECT_EQ(lines(p.out).size(), 4u);
  // --video: the extension is honoured (v.avi was written as v.mp4) or refused.
  const std::string avi = (dir_ / "v.avi").string();
  const Result v = run("render " + scenario_ + " --method random --video " + avi);
  EXPECT_EQ(v.code, 0) << last_stderr();
  EXPECT_TRUE(fs::is_regular_file(avi));
  EXPECT_FALSE(fs::exists(dir_ / "v.mp4"));
  EXPECT_NE(last_stderr().find("MJPG"), std::string::npos) << last_stderr();
  EXPECT_EQ(run("render " + scenario_ + " --method random --video " + (dir_ / "v").string()).code, 2);
  EXPECT_NE(one_err().find(".mp4 or .avi"), std::string::npos) << one_err();
}

TEST_F(Hardening, OtherCommandsRunOnRankZeroAlone) {
  // Under mpirun (its rank variable set) only run and sweep split work; every other
  // command runs on rank 0 and exits 0 at once elsewhere (both ranks printed, or
  // wrote one file).
  const std::string model = (dir_ / "m.ammmodel").string();
  for (const char* var : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"}) {
    const std::string cmd = "env " + std::string(var) + "=1 " + std::getenv("AMM_BIN") + " validate " + scenario_ +
                            " 2>" + stderr_path();
    FILE* f = popen(cmd.c_str(), "r");
    ASSERT_NE(f, nullptr);
    char buf[256];
    std::string out;
    std::size_t n;
    while ((n = fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
    EXPECT_EQ(WEXITSTATUS(pclose(f)), 0) << var;
    EXPECT_EQ(out, "") << var;
    EXPECT_EQ(last_stderr(), "") << var;
  }
  const char* bin = std::getenv("AMM_BIN");
  EXPECT_EQ(std::system(("env OMPI_COMM_WORLD_RANK=1 " + std::string(bin) + " train " + scenario_ +
                         " --method lmd_code -q --out " + model).c_str()), 0);
  EXPECT_FALSE(fs::exists(model));
  const std::string zero = "env OMPI_COMM_WORLD_RANK=0 " + std::string(bin) + " validate " + scenario_ + " >/dev/null";
  EXPECT_EQ(std::system(zero.c_str()), 0);
}
