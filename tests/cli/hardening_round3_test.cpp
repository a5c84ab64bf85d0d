// Hardening of the `amm` program, round 3 (docs/RELIABILITY.md).
#include "tests/support/cli_support.h"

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
  EXPECT_EQ(
      run("run " + scenario_ + " -q --no-figures --set methods=[random] --set 'output.dir=\"" + x + "\\0y\"'").code, 2);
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
  for (const std::string& cmd :
       {"validate " + scenario_ + " --set seeds=1000 --set episode.steps=100000",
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
  const std::string args =
      "run " + scenario_ + " --set layouts=[circular] --set methods=[random,lmd_code] --no-figures -q --out " + out;
  ASSERT_EQ(run(args).code, 0) << last_stderr();
  // A stage per method (experiment/stages.h).
  const std::string stage = out + "/stages/circular__seed5__random.test.csv";
  const std::string learned = out + "/stages/circular__seed5__lmd_code.test.csv";
  const std::string good = amm::read_file(stage), good_learned = amm::read_file(learned);
  const std::string summary = without_seconds(amm::read_file(out + "/summary.json"));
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
    const bool of_learned = line.starts_with("model,lmd_code");
    const std::string& file = of_learned ? learned : stage;
    forge_stage(file, [&](std::string body) {
      const std::string name = line.substr(0, line.find(',', 6) + 1);
      const std::size_t at = body.find(name);
      const std::size_t end = body.find(',', at + line.size());
      return body.substr(0, at) + line + body.substr(end + 1);
    });
    ASSERT_EQ(run(args).code, 0) << last_stderr();
    EXPECT_NE(last_stderr().find("not reusing " + file), std::string::npos) << line << ": " << last_stderr();
    EXPECT_EQ(amm::read_file(file), of_learned ? good_learned : good) << line;
    EXPECT_EQ(without_seconds(amm::read_file(out + "/summary.json")), summary) << line;
  }
  // The unchanged stage is reused without a word.
  ASSERT_EQ(run(args).code, 0) << last_stderr();
  EXPECT_EQ(last_stderr().find("not reusing"), std::string::npos) << last_stderr();
}

TEST_F(Hardening, WideNumbersPrintInFull) {
  // A 64-byte buffer cut them (1e100 printed as about 1e62).
  EXPECT_EQ(amm::format_fixed(1e100, 0),
            "10000000000000000159028911097599180468360808563945281389781327557747838772170381060813469985856815104");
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
  { std::ofstream(junk) << "JUNKJUNKJUNKJUNKJUNKJUNK"; }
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
  ASSERT_EQ(run("train " + scenario_ +
                " --set methods=[lmd_code] --set layouts=[circular] --method lmd_code -q --out " + model)
                .code,
            0)
      << last_stderr();
  const amm::ModelExpectation e = amm::model_expectation(s, "lmd_code");
  EXPECT_NO_THROW(amm::load_model(model, hash, &e));
  fs::resize_file(model, std::uintmax_t{3900} << 20);
  try {
    amm::load_model(model, hash, &e);
    ADD_FAILURE() << "loaded";
  } catch (const amm::ModelError& err) {
    EXPECT_NE(std::string(err.what()).find("more than a model of this scenario can have"), std::string::npos)
        << err.what();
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
  const std::string slow = scenario_ +
                           " --set layouts=[circular] --set methods=[lmd_code]"
                           " --set domain_shift.train_environments=50000 --set episode.steps=900";
  const fs::path a = dir_ / "a", b = dir_ / "b", c = dir_ / "c";
  fs::create_directories(a / "curves.csv");
  fs::create_directories(b);
  ASSERT_EQ(mkfifo((b / "summary.json").c_str(), 0600), 0);
  fs::create_directories(c);
  std::ofstream(c / "models") << "x";
  const fs::path fifo = dir_ / "f.png";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& args :
       {"run " + slow + " --out " + a.string(), "run " + slow + " --out " + b.string(),
        "run " + slow + " --out " + c.string(), "render " + slow + " --method lmd_code --png " + fifo.string(),
        "render " + slow + " --method lmd_code --video " + (dir_ / "v.mkv").string()}) {
    EXPECT_EQ(wait_exit(spawn(args), 60), 2) << args;
    expect_one_line(one_err(), args);
  }
  EXPECT_TRUE(is_fifo_path(b / "summary.json"));
  // Temporary files of a killed run are removed when the next run starts; a live
  // process's are not.
  const fs::path out = dir_ / "r";
  fs::create_directories(out / "stages");
  const fs::path dead = out / "stages" / "circular__seed5__random.test.csv.tmp-999999999";
  const fs::path dead_video = out / "ep.tmp-999999999.mp4";
  const fs::path live = out / ("curves.csv.tmp-" + std::to_string(::getpid()));
  for (const fs::path& p : {dead, dead_video, live}) std::ofstream(p) << "half";
  ASSERT_EQ(
      run("run " + scenario_ + " --set layouts=[circular] --set methods=[random] -q --no-figures --out " + out.string())
          .code,
      0)
      << last_stderr();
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
  EXPECT_NE(one_err().find(".mp4, .webm or .avi"), std::string::npos) << one_err();
}

TEST_F(Hardening, OtherCommandsRunOnRankZeroAlone) {
  // Under mpirun (its rank variable set) only run and sweep split work; every other
  // command runs on rank 0 and exits 0 at once elsewhere (both ranks printed, or
  // wrote one file).
  const std::string model = (dir_ / "m.ammmodel").string();
  for (const char* var : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"}) {
    const std::string cmd =
        "env " + std::string(var) + "=1 " + std::getenv("AMM_BIN") + " validate " + scenario_ + " 2>" + stderr_path();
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
                         " --method lmd_code -q --out " + model)
                            .c_str()),
            0);
  EXPECT_FALSE(fs::exists(model));
  const std::string zero = "env OMPI_COMM_WORLD_RANK=0 " + std::string(bin) + " validate " + scenario_ + " >/dev/null";
  EXPECT_EQ(std::system(zero.c_str()), 0);
}
