// Hardening of the `amm` program, rounds 1-2 (docs/RELIABILITY.md).
#include "tests/support/cli_support.h"

// ------------------------------------------------------------------------------------
// Hardening (docs/RELIABILITY.md): every input bounded, every output safe, every file
// checked, Ctrl-C everywhere. One test per defect class.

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
  const Result r =
      run("run " + scenario_ + " --quiet --no-figures --out " + (dir_ / "x").string() +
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
  ASSERT_EQ(
      run("train " + scenario_ + set + " --set actions.translation_steps=[10] --method lmd_code -q --out " + model)
          .code,
      0)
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
  for (const std::string& args : {"describe " + scenario_ + slow + " --pose 0,0,0", "poles " + scenario_ + slow}) {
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
  const std::string slow = scenario_ +
                           " --set layouts=[circular] --set methods=[lmd_code]"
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
