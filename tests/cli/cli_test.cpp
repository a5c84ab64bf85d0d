// End-to-end tests of the `amm` program (the binary is passed in AMM_BIN by CTest).
#include "render/image.h"
#include "tests/support/cli_support.h"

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

// `validate` checks sweep files too (told by their 'scenario' key): every point loaded.
TEST_F(Cli, ValidateChecksSweepFilesPointByPoint) {
  const std::string sweep = (dir_ / "s.yaml").string();
  std::ofstream(sweep) << "scenario: " << scenario_ << "\npoints:\n  - nnql.epochs=1\n  - nnql.epochs=2\n";
  const Result ok = run("validate " + sweep + " " + scenario_);
  EXPECT_EQ(ok.code, 0) << last_stderr();
  EXPECT_EQ(ok.out, "ok " + sweep + " (sweep, 2 points)\nok " + scenario_ + "\n");
  const std::string bad = (dir_ / "bad_sweep.yaml").string();
  std::ofstream(bad) << "scenario: " << scenario_ << "\npoints:\n  - nnql.epochs=1\n  - nnql.epochs=abc\n";
  EXPECT_EQ(run("validate " + bad).code, 2);
  const std::string err = last_stderr();
  EXPECT_NE(err.find(bad + ":4:5: point 1: --set nnql.epochs=abc"), std::string::npos) << err;
  for (const char* shipped :
       {"shift_fraction", "origin_snap", "descriptor_cell", "place_classes", "rrf_length", "train_environments"}) {
    const std::string f = std::string(AMM_SOURCE_DIR) + "/scenarios/sweeps/" + shipped + ".yaml";
    EXPECT_EQ(run("validate " + f).code, 0) << last_stderr();
  }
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
  for (const std::string& args :
       {"poles " + scenario_ + " --env test:99", "poles " + scenario_ + " --env bogus",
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
  EXPECT_NE(last_stderr().find("codec H.264 'avc1'"), std::string::npos) << last_stderr();
  // The figure, its legend and caption fit in --size.
  const amm::Image img = amm::read_image(png);
  EXPECT_LE(img.width, 600);
  EXPECT_LE(img.height, 600);
  EXPECT_GT(img.height, 400);  // two rows of 200 px frames, then the legend
  EXPECT_EQ(run("render " + scenario_ + " --episode train:1 --png " + png).code, 2);
  EXPECT_EQ(run("render " + scenario_ + " --episode test:1").code, 2);  // nothing to write
}

// --figure takes its format from --format or the extension; contradictions are exit 2
// before any work.
TEST_F(Cli, RenderWritesTheFigureInTheFormatAsked) {
  const std::string base = "render " + scenario_ + " --episode test:1 --method random --steps 1,4 ";
  const std::string svg = (dir_ / "ep.svg").string(), pdf = (dir_ / "ep").string();
  ASSERT_EQ(run(base + "--figure " + svg).code, 0) << last_stderr();
  EXPECT_NE(amm::read_file(svg).find("<svg"), std::string::npos);
  ASSERT_EQ(run(base + "--figure " + pdf + " --format pdf").code, 0) << last_stderr();
  EXPECT_EQ(amm::read_file(pdf).rfind("%PDF-", 0), 0u);
  const std::string png = (dir_ / "x.png").string();
  EXPECT_EQ(run(base + "--figure " + png + " --format svg").code, 2);
  EXPECT_NE(one_err().find("contradicts"), std::string::npos) << one_err();
  EXPECT_EQ(run(base + "--png " + (dir_ / "x.svg").string()).code, 2);
  EXPECT_EQ(run(base + "--figure " + (dir_ / "x").string()).code, 2);  // no format at all
  EXPECT_EQ(run(base + "--figure " + png + " --format tiff").code, 2);
  EXPECT_EQ(run(base + "--format svg").code, 2);
  EXPECT_EQ(run(base + "--png " + png + " --figure " + svg).code, 2);
  EXPECT_FALSE(fs::exists(png));
}

// --trace writes one row per step 0..T whose poses chain by their moves and whose new
// poles add up to the detected count; a localized step reports a pose on the a-priori
// map within the success radius; with exact odometry the own pose is the true pose.
TEST_F(Cli, RenderWritesATrace) {
  const std::string trace = (dir_ / "ep.csv").string();
  ASSERT_EQ(run("render " + scenario_ + " --episode test:1 --method forward --trace " + trace).code, 0)
      << last_stderr();
  const std::string text = amm::read_file(trace);
  const std::vector<std::string_view> lines = amm::split(text, '\n');
  ASSERT_GE(lines.size(), 3u);
  std::string header =
      "step,x,y,heading_deg,move_x,move_y,new_poles,detected,localized,"
      "est_x,est_y,est_heading_deg,est_map,frame_x,frame_y,frame_heading_deg,action";
  for (const char* c : {"q_", "n_"})
    for (int a = 0; a < 24; ++a) header += "," + std::string(c) + std::to_string(a);
  EXPECT_EQ(lines[0], header);
  int rows = 0, total = 0, localized = 0;
  double x = 0, y = 0;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    const std::vector<std::string_view> sv = amm::split(lines[i], ',');
    const std::vector<std::string> f(sv.begin(), sv.end());
    ASSERT_EQ(f.size(), 17u + 48u) << lines[i];
    EXPECT_EQ(std::stoi(f[0]), rows);
    EXPECT_EQ(std::stoi(f[16]), rows == 0 ? -1 : std::stoi(f[16]));
    for (std::size_t c = 17; c < f.size(); ++c) EXPECT_EQ(f[c], "") << "forward shows no scores";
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

// --trace of a planner that explains its choices: at every decision the action taken has
// a score, as has every action with one, and the taken one is a best score
// (lookahead_oracle's total; the first-move count beside it).
// NNQL (lmd_code, a model trained on the fly): Q-values and neighbour counts, and the
// greedy choice has the largest Q.
TEST_F(Cli, RenderTraceShowsWhatThePlannerWeighed) {
  for (const char* method : {"lookahead_oracle", "lmd_code"}) {
    const std::string trace = (dir_ / (std::string(method) + ".csv")).string();
    ASSERT_EQ(run("render " + scenario_ + " --episode test:0 --method " + method + " -q --trace " + trace).code, 0)
        << last_stderr();
    const std::string text = amm::read_file(trace);  // kept: the lines are views into it
    const std::vector<std::string_view> lines = amm::split(text, '\n');
    int decisions = 0;
    for (std::size_t i = 2; i < lines.size(); ++i) {
      if (lines[i].empty()) continue;
      const std::vector<std::string_view> sv = amm::split(lines[i], ',');
      const std::vector<std::string> f(sv.begin(), sv.end());
      ASSERT_EQ(f.size(), 17u + 48u) << lines[i];
      const int action = std::stoi(f[16]);
      if (action < 0) continue;
      ++decisions;
      const auto q = 17 + static_cast<std::size_t>(action), n = q + 24;
      ASSERT_FALSE(f[q].empty()) << lines[i];
      ASSERT_FALSE(f[n].empty()) << lines[i];
      for (std::size_t a = 0; a < 24; ++a) {
        if (!f[17 + a].empty()) {
          EXPECT_LE(std::stod(f[17 + a]), std::stod(f[q])) << lines[i];
        }
        if (!f[41 + a].empty()) {
          EXPECT_GE(std::stoi(f[41 + a]), 0) << lines[i];
        }
      }
    }
    EXPECT_GT(decisions, 10) << method;
  }
}

// --reuse: a run or a sweep takes the stages another folder played under its settings
// (random's, when only a learning setting changed), and gets a fresh run's curves.
TEST_F(Cli, RunAndSweepReuseTheStagesOfAnotherFolder) {
  const std::string set = " --set methods=[random,lmd_code] --set layouts=[circular] --no-figures -q";
  const std::string a = (dir_ / "a").string(), b = (dir_ / "b").string(), fresh = (dir_ / "fresh").string();
  ASSERT_EQ(run("run " + scenario_ + set + " --out " + a).code, 0) << last_stderr();
  const std::string other = set + " --set nnql.alpha=0.4";
  ASSERT_EQ(run("run " + scenario_ + other + " --reuse " + a + " --out " + b).code, 0) << last_stderr();
  ASSERT_EQ(run("run " + scenario_ + other + " --out " + fresh).code, 0) << last_stderr();
  EXPECT_EQ(amm::read_file(b + "/curves.csv"), amm::read_file(fresh + "/curves.csv"));
  EXPECT_NE(amm::read_file(b + "/curves.csv"), amm::read_file(a + "/curves.csv"));
  EXPECT_NE(amm::read_file(b + "/summary.json").find("\"stages_run\": 1, \"stages_reused\": 1"), std::string::npos)
      << amm::read_file(b + "/summary.json");
  EXPECT_NE(amm::read_file(fresh + "/summary.json").find("\"stages_run\": 2, \"stages_reused\": 0"), std::string::npos);
  // A stage to play whose model is in a --reuse folder: loaded, not trained.
  const std::string m = (dir_ / "m").string();
  ASSERT_EQ(run("run " + scenario_ + set + " --set domain_shift.test_environments=4 --reuse " + a + " --out " + m).code,
            0)
      << last_stderr();
  EXPECT_NE(amm::read_file(m + "/summary.json").find("\"models_trained\": 0, \"models_loaded\": 1"), std::string::npos)
      << amm::read_file(m + "/summary.json");
  // A sweep given a run folder and a sweep folder: its points' stages are found in both.
  const std::string sweep = (dir_ / "s.yaml").string(), s1 = (dir_ / "s1").string(), s2 = (dir_ / "s2").string();
  std::ofstream(sweep) << "scenario: " << scenario_ << "\ngrid:\n  nnql.alpha: [0.1, 0.4]\n";
  ASSERT_EQ(run("sweep " + sweep + set + " --reuse " + b + " --out " + s1).code, 0) << last_stderr();
  EXPECT_NE(amm::read_file(s1 + "/point0/summary.json").find("\"stages_run\": 1, \"stages_reused\": 1"),
            std::string::npos);  // random from b, the learned method at alpha 0.1 played here
  EXPECT_NE(amm::read_file(s1 + "/point1/summary.json").find("\"stages_run\": 0, \"stages_reused\": 2"),
            std::string::npos);  // both from b
  ASSERT_EQ(run("sweep " + sweep + set + " --reuse " + s1 + " --out " + s2).code, 0) << last_stderr();
  for (const char* p : {"/point0", "/point1"}) {
    EXPECT_NE(amm::read_file(s2 + p + "/summary.json").find("\"stages_run\": 0, \"stages_reused\": 2"),
              std::string::npos)
        << p;
    EXPECT_EQ(amm::read_file(s2 + p + "/curves.csv"), amm::read_file(s1 + p + "/curves.csv")) << p;
  }
  EXPECT_EQ(amm::read_file(s1 + "/point1/curves.csv"), amm::read_file(fresh + "/curves.csv"));
  // A folder that is not there is a usage error, before any work.
  for (const std::string& cmd : {"run " + scenario_ + set + " --reuse " + (dir_ / "none").string() + " --out " + b,
                                 "sweep " + sweep + set + " --reuse " + sweep + " --out " + s2}) {
    EXPECT_EQ(run(cmd).code, 2) << cmd;
    EXPECT_NE(last_stderr().find("--reuse "), std::string::npos) << last_stderr();
  }
}
