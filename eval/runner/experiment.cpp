#include "eval/runner/experiment.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>

#include "agent/model.h"
#include "agent/training.h"
#include "core/atomic_file.h"
#include "core/binary_io.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "core/statistics.h"
#include "core/text.h"
#include "eval/runner/episode_record.h"
#include "eval/method.h"
#include "eval/matching/ransac_localizer.h"
#include "eval/runner/step_localizer.h"
#include "eval/runner/work_split.h"

namespace amm {

namespace {

namespace fs = std::filesystem;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The scenario reduced to what one layout's results depend on.
Scenario reduced(const Scenario& s, const LayoutDef& layout) {
  Scenario r = s;
  r.name = "stage";
  r.seeds = 1;
  r.layouts = {layout};
  r.output = OutputDef{};
  return r;
}

std::uint64_t stage_hash(const Scenario& s, const LayoutDef& layout) {
  return fnv1a64(to_yaml(reduced(s, layout)));
}

// The candidate maps' localizers of test environment k.
std::vector<std::unique_ptr<RansacLocalizer>> candidate_localizers(const Scenario& s, const EnvironmentSet& envs,
                                                                   std::uint64_t seed, int k) {
  std::vector<std::unique_ptr<RansacLocalizer>> maps;
  for (const int id : candidate_maps(s, envs, seed, k)) {
    maps.push_back(std::make_unique<RansacLocalizer>(envs.train(id).map, s.localization.ransac));
  }
  return maps;
}

// One test episode of one method, exactly as the runner plays it.
EpisodeTrace play_test_episode(const Scenario& s, const LayoutDef& layout, const Environment& env,
                               const std::vector<std::unique_ptr<RansacLocalizer>>& maps, Planner& planner,
                               const std::string& method, std::uint64_t seed, std::size_t k,
                               std::vector<std::uint8_t>& localized, EpisodeRecord* record) {
  Rng start = Rng::stream(seed, "test-start", k);
  Rng rng = Rng::stream(seed, "test/" + method, k);
  StepLocalizer observer(maps, s.localization, Rng::stream(seed, "localize/" + method, k), localized, record);
  return run_episode(env.map, method_setup(s, layout, method), planner, start, rng, &observer);
}

struct TrainedMethod {
  NnqlModel model;
  StageSeconds seconds;
  long train_steps = 0;
  // The memory's size as trained or loaded here (a model moved between ranks reports
  // the sizes of the one it was made from).
  std::size_t items = 0, bytes = 0;
};

// models/<layout>__<method>__seed<S>.ammmodel: one folder holds every replicate's.
std::string model_path(const std::string& dir, const LayoutDef& layout, const std::string& method,
                       std::uint64_t seed) {
  return dir + "/" + layout.name + "__" + method + "__seed" + std::to_string(seed) + ".ammmodel";
}

long planned_train_steps(const Scenario& s) {
  return static_cast<long>(s.domain_shift.train_environments) * s.nnql.epochs * s.episode.steps;
}

void note_sizes(TrainedMethod& t) {
  t.items = t.model.planner->memory().items();
  t.bytes = t.model.planner->memory().bytes();
}

// A finished model from options' folders (models_dir first, then out_dir/models), if one
// matches the scenario.
std::optional<TrainedMethod> find_model(const Scenario& s, const LayoutDef& layout, const MethodSpec& spec,
                                        const RunOptions& options) {
  const std::uint64_t hash = model_hash(s, layout, spec.name);
  std::vector<std::string> candidates;
  if (!options.models_dir.empty()) {
    candidates.push_back(model_path(options.models_dir, layout, spec.name, s.seed));
    // A model written by `amm train --out DIR/<layout>__<method>.ammmodel`.
    candidates.push_back(options.models_dir + "/" + layout.name + "__" + spec.name + ".ammmodel");
  }
  if (!options.out_dir.empty()) candidates.push_back(model_path(options.out_dir + "/models", layout, spec.name, s.seed));
  for (const std::string& path : candidates) {
    if (!fs::exists(path)) continue;
    try {
      TrainedMethod out;
      out.train_steps = planned_train_steps(s);
      const ModelExpectation expect = model_expectation(s, spec.name);
      out.model = load_model(path, hash, &expect);
      out.seconds.reused = true;
      note_sizes(out);
      return out;
    } catch (const InputError& e) {
      // A stale model (another scenario) is retrained; a damaged or unreadable one too,
      // said aloud (ModelError, IoError).
      std::fprintf(stderr, "amm: not reusing %s: %s\n", path.c_str(), e.what());
    }
  }
  return std::nullopt;
}

// `show_progress` false: no bars (models trained side by side share one outer bar).
TrainedMethod obtain_model(const Scenario& s, const LayoutDef& layout, const MethodSpec& spec,
                           const EnvironmentSet& envs, const RunOptions& options, bool show_progress = true) {
  if (std::optional<TrainedMethod> found = find_model(s, layout, spec, options)) return std::move(*found);
  const std::uint64_t hash = model_hash(s, layout, spec.name);
  TrainedMethod out;

  const std::uint64_t seed = layout_seed(s, layout) ^ hash_name(spec.name);
  const EpisodeSetup setup = method_setup(s, layout, spec.name);
  const std::string label = layout.name + "/" + spec.name;
  auto t0 = std::chrono::steady_clock::now();
  out.model.method = spec.name;
  out.model.ics = spec.ics;
  if (spec.state == StateKind::Rrf) {
    std::vector<std::uint64_t> codes;
    {
      std::optional<ProgressBar> bar;
      if (show_progress) bar.emplace(label + " explore", static_cast<std::size_t>(envs.def().train_environments));
      codes = collect_descriptors(envs, setup, seed, options.threads, bar ? &*bar : nullptr);
      if (bar) bar->finish();
    }
    out.seconds.explore = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    std::optional<ProgressBar> bar;
    if (show_progress) bar.emplace(label + " place classes", static_cast<std::size_t>(s.vpr.iterations));
    Rng rng = Rng::stream(seed, "place-classes", 0);
    PlaceClasses classes = build_place_classes(codes, s.vpr, rng, options.threads, nullptr, bar ? &*bar : nullptr);
    if (bar) bar->finish();
    out.model.recognizer = std::make_unique<KMeansPlaceRecognizer>(std::move(classes));
    out.seconds.cluster = seconds_since(t0);
  }
  t0 = std::chrono::steady_clock::now();
  const ActionSet actions(setup.actions);
  out.model.planner = std::make_unique<NnqlPlanner>(spec.name, s.nnql, spec.state, actions.size(),
                                                    out.model.recognizer.get(), s.rrf);
  {
    std::optional<ProgressBar> bar;
    if (show_progress) {
      bar.emplace(label + " Q-learning",
                  static_cast<std::size_t>(envs.def().train_environments) * static_cast<std::size_t>(s.nnql.epochs));
    }
    const TrainingStats stats = train_q(*out.model.planner, envs, setup, seed, s.nnql.epochs, bar ? &*bar : nullptr);
    if (bar) bar->finish();
    out.train_steps = stats.steps;
  }
  out.seconds.train = seconds_since(t0);
  note_sizes(out);
  if (!options.out_dir.empty()) {
    fs::create_directories(options.out_dir + "/models");
    save_model(model_path(options.out_dir + "/models", layout, spec.name, s.seed), out.model, hash);
  }
  return out;
}

// Stage files (docs/DESIGN.md, "Runs, stages, figures"): the test episodes of one
// layout in one replicate, every method's per-episode outcomes, behind a header line
// with the stage hash and a checksum of the body. A file that fails any check is
// reported and recomputed, never trusted.
std::string stage_path(const RunOptions& o, const LayoutDef& layout, std::uint64_t seed) {
  return o.out_dir + "/stages/" + layout.name + "__seed" + std::to_string(seed) + ".test.csv";
}

constexpr const char* kStageMagic = "# amm test stage v2";

std::string encode_stage(std::uint64_t hash, const std::vector<MethodRun>& runs) {
  std::string body;
  for (const MethodRun& r : runs) {
    // The model's sizes travel with the stage, so a resumed run reports what the first
    // one did without loading the models.
    body += "model," + r.method + ',' + std::to_string(r.model_items) + ',' + std::to_string(r.model_bytes) + ',' +
            std::to_string(r.train_steps) + '\n';
    for (std::size_t e = 0; e < r.episodes.size(); ++e) {
      const EpisodeOutcome& o = r.episodes[e];
      body += r.method + ',' + std::to_string(e) + ',' + std::to_string(o.poles) + ',';
      for (std::size_t t = 0; t < o.detected.size(); ++t) body += (t ? " " : "") + std::to_string(o.detected[t]);
      body += ',';
      for (const std::uint8_t l : o.localized) body += l ? '1' : '0';
      body += '\n';
    }
  }
  return std::string(kStageMagic) + " hash=" + hex(hash) + " body=" + hex(fnv1a64(body)) + "\n" + body;
}

// Fills runs[m].episodes from the stage text; returns an empty string on success, else
// what was wrong.
std::string decode_stage(const std::string& text, std::uint64_t hash, int episodes, int steps,
                         std::vector<MethodRun>& runs) {
  const std::size_t eol = text.find('\n');
  if (eol == std::string::npos) return "no header line";
  const std::string header = text.substr(0, eol);
  const std::string body = text.substr(eol + 1);
  if (header.rfind(kStageMagic, 0) != 0) return "not an amm test stage (v2)";
  if (header != std::string(kStageMagic) + " hash=" + hex(hash) + " body=" + hex(fnv1a64(body))) {
    return header.find("hash=" + hex(hash)) == std::string::npos ? "made by another scenario"
                                                                    : "checksum mismatch (the file was changed)";
  }
  const auto lines = split(body, '\n');
  const std::size_t want = runs.size() * (1 + static_cast<std::size_t>(episodes));
  if (lines.size() != want + 1 || !lines.back().empty()) return "wrong number of lines";
  std::size_t line = 0;
  for (MethodRun& r : runs) {
    {
      const auto f = split(lines[line], ',');
      const auto items = f.size() == 5 ? parse_int(f[2]) : std::nullopt;
      const auto bytes = f.size() == 5 ? parse_int(f[3]) : std::nullopt;
      const auto train = f.size() == 5 ? parse_int(f[4]) : std::nullopt;
      if (f.size() != 5 || f[0] != "model" || f[1] != r.method || !items || !bytes || !train || *items < 0 ||
          *bytes < 0 || *train < 0) {
        return "line " + std::to_string(line + 2) + ": expected model," + r.method + ",ITEMS,BYTES,STEPS";
      }
      r.model_items = static_cast<std::size_t>(*items);
      r.model_bytes = static_cast<std::size_t>(*bytes);
      r.train_steps = static_cast<long>(*train);
      ++line;
    }
    r.episodes.assign(static_cast<std::size_t>(episodes), EpisodeOutcome{});
    for (int e = 0; e < episodes; ++e, ++line) {
      const auto f = split(lines[line], ',');
      const std::string where = "line " + std::to_string(line + 2) + ": ";
      if (f.size() != 5 || f[0] != r.method || parse_int(f[1]) != e) return where + "expected " + r.method + "," + std::to_string(e);
      const auto poles = parse_int(f[2]);
      if (!poles || *poles < 0 || *poles > 100'000'000) return where + "bad pole count";
      EpisodeOutcome& o = r.episodes[static_cast<std::size_t>(e)];
      o.poles = static_cast<int>(*poles);
      const auto counts = split(f[3], ' ');
      if (counts.size() != static_cast<std::size_t>(steps) + 1 || f[4].size() != counts.size()) {
        return where + "expected " + std::to_string(steps + 1) + " steps";
      }
      int last = 0;
      for (const auto c : counts) {
        const auto v = parse_int(c);
        if (!v || *v < last || *v > *poles) return where + "bad detected count";
        last = static_cast<int>(*v);
        o.detected.push_back(last);
      }
      for (const char ch : f[4]) {
        if (ch != '0' && ch != '1') return where + "bad localized flags";
        o.localized.push_back(ch == '1');
      }
    }
  }
  return "";
}

}  // namespace

std::uint64_t layout_seed(const Scenario& s, const LayoutDef& layout) {
  return Rng::stream(s.seed, "layout/" + layout.name, 0).next_u64();
}

EnvironmentSet make_environment_set(const Scenario& s, const LayoutDef& layout) {
  const std::uint64_t seed = layout_seed(s, layout);
  Rng rng = Rng::stream(seed, "prototype", 0);
  return EnvironmentSet(make_prototype(layout, rng), s.domain_shift, seed, s.robot.orf.max_range);
}

std::vector<int> candidate_maps(const Scenario& s, const EnvironmentSet& envs, std::uint64_t seed, int k) {
  const int source = envs.test_source(k);
  std::vector<int> ids{source};
  const int available = envs.def().train_environments - 1;
  const int want = std::min(s.localization.dummy_maps, available);
  Rng rng = Rng::stream(seed, "dummy-maps", static_cast<std::uint64_t>(k));
  while (static_cast<int>(ids.size()) < 1 + want) {
    const int id = static_cast<int>(rng.below(static_cast<std::uint64_t>(envs.def().train_environments)));
    if (std::find(ids.begin(), ids.end(), id) == ids.end()) ids.push_back(id);
  }
  return ids;
}

EpisodeSetup method_setup(const Scenario& s, const LayoutDef& layout, const std::string& method) {
  EpisodeSetup setup = s.episode_setup(layout);
  setup.perception.ics.mode = method_spec(method).ics;
  return setup;
}

std::uint64_t model_hash(const Scenario& s, const LayoutDef& layout, const std::string& method) {
  Scenario r = reduced(s, layout);
  r.methods = {method};
  r.domain_shift.test_environments = DomainShiftDef{}.test_environments;  // test-only
  r.localization = LocalizationDef{};                                     // test-only
  r.nnql.unseen = NnqlDef{}.unseen;                                       // test-only
  return fnv1a64(to_yaml(r));
}

Scenario replicate_scenario(const Scenario& s, int k) {
  Scenario r = s;
  r.seed = s.seed + static_cast<std::uint64_t>(k);
  r.seeds = 1;
  return r;
}

namespace {

// The planner of one test episode: a test copy of the trained model, or a fresh
// planner for the methods without one.
std::unique_ptr<Planner> test_planner(const Scenario& s, const MethodSpec& spec, const TrainedMethod* trained) {
  if (spec.learned) return trained->model.planner->test_copy(s.nnql.unseen);
  return make_unlearned_planner(spec);
}

// One (replicate, layout): its scenario, environments and trained models.
struct LayoutUnit {
  Scenario scenario;  // the replicate's
  const LayoutDef* layout = nullptr;
  std::optional<EnvironmentSet> envs;
  std::vector<std::unique_ptr<TrainedMethod>> trained;  // per method (null: no model)
};

// A learned model of one unit.
struct ModelJob {
  std::size_t unit, method;
};

std::vector<ModelJob> model_jobs(std::vector<LayoutUnit>& units) {
  std::vector<ModelJob> jobs;
  for (std::size_t u = 0; u < units.size(); ++u) {
    units[u].trained.resize(units[u].scenario.methods.size());
    for (std::size_t m = 0; m < units[u].scenario.methods.size(); ++m) {
      if (method_spec(units[u].scenario.methods[m]).learned) jobs.push_back({u, m});
    }
  }
  return jobs;
}

// Trains (or loads) the models of `jobs`. Models are independent, so with more models
// than threads they train side by side, one thread each; otherwise one after another on
// all threads. Either way every byte is the same.
void obtain_models(std::vector<LayoutUnit>& units, const std::vector<ModelJob>& jobs, const RunOptions& options) {
  const int threads = resolve_threads(options.threads);
  const auto run = [&](const ModelJob& j, const RunOptions& o, bool progress) {
    LayoutUnit& u = units[j.unit];
    u.trained[j.method] = std::make_unique<TrainedMethod>(
        obtain_model(u.scenario, *u.layout, method_spec(u.scenario.methods[j.method]), *u.envs, o, progress));
  };
  if (static_cast<int>(jobs.size()) < 2 || threads < 2) {
    for (const ModelJob& j : jobs) run(j, options, true);
    return;
  }
  RunOptions one = options;
  one.threads = 1;
  ProgressBar bar("models (" + std::to_string(jobs.size()) + ", side by side)", jobs.size());
  parallel_for(jobs.size(), threads, [&](std::size_t i) { run(jobs[i], one, false); }, &bar);
  bar.finish();
}

// A model as it travels between ranks: what the stage reports of it, then its bytes.
void encode_model(ByteWriter& w, const TrainedMethod& t, const std::string& bytes) {
  w.u8(t.seconds.reused ? 1 : 0);
  w.f64(t.seconds.explore);
  w.f64(t.seconds.cluster);
  w.f64(t.seconds.train);
  w.u64(static_cast<std::uint64_t>(t.train_steps));
  w.u64(t.items);
  w.u64(t.bytes);
  w.u64(bytes.size());
  w.bytes(bytes);
}

// Reads one model written by encode_model(); returns its bytes, fills the rest of `t`.
std::string_view decode_model(ByteReader& r, TrainedMethod& t) {
  t.seconds.reused = r.u8() != 0;
  t.seconds.explore = r.f64();
  t.seconds.cluster = r.f64();
  t.seconds.train = r.f64();
  t.train_steps = static_cast<long>(r.u64());
  t.items = r.u64();
  t.bytes = r.u64();
  return r.bytes(r.u64());
}

// The models of every unit on every rank of a cluster of two or more (docs/SCALING.md):
// rank 0 loads the finished ones; the i-th model still to train is trained by rank
// owner(i, ranks) without touching any file; rank 0 writes the new model files and sends
// every model to every rank, which rebuilds it from its bytes.
void obtain_models_across(Cluster& cluster, std::vector<LayoutUnit>& units, const RunOptions& options) {
  const std::vector<ModelJob> jobs = model_jobs(units);
  const auto spec_of = [&](const ModelJob& j) -> const MethodSpec& {
    return method_spec(units[j.unit].scenario.methods[j.method]);
  };
  const auto hash_of = [&](const ModelJob& j) {
    return model_hash(units[j.unit].scenario, *units[j.unit].layout, spec_of(j).name);
  };
  const std::string todo_bytes = checked_broadcast(cluster, [&] {
    ByteWriter w;
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      LayoutUnit& u = units[jobs[j].unit];
      if (auto found = find_model(u.scenario, *u.layout, spec_of(jobs[j]), options)) {
        u.trained[jobs[j].method] = std::make_unique<TrainedMethod>(std::move(*found));
      } else {
        w.u32(static_cast<std::uint32_t>(j));
      }
    }
    return w.data();
  });
  ByteReader todo_reader(todo_bytes);
  std::vector<std::size_t> todo;  // indices into jobs
  while (todo_reader.remaining() > 0) todo.push_back(todo_reader.u32());
  const auto share = [&](int rank) {
    std::vector<ModelJob> out;
    for (std::size_t i = 0; i < todo.size(); ++i) {
      if (owner(i, cluster.size()) == rank) out.push_back(jobs[todo[i]]);
    }
    return out;
  };

  RunOptions bare = options;  // train only: no file is read or written here
  bare.out_dir.clear();
  bare.models_dir.clear();
  const std::vector<std::string> trained = checked_gather(cluster, [&] {
    const std::vector<ModelJob> mine = share(cluster.rank());
    obtain_models(units, mine, bare);
    ByteWriter w;
    for (const ModelJob& j : mine) {
      const TrainedMethod& t = *units[j.unit].trained[j.method];
      encode_model(w, t, serialize_model(t.model, hash_of(j)));
    }
    return w.data();
  });

  const std::string all = checked_broadcast(cluster, [&] {
    // The models trained on the other ranks, by job.
    std::vector<std::unique_ptr<TrainedMethod>> remote(jobs.size());
    std::vector<std::string> remote_bytes(jobs.size());
    for (int r = 1; r < cluster.size(); ++r) {
      ByteReader in(trained[static_cast<std::size_t>(r)]);
      for (std::size_t i = 0; i < todo.size(); ++i) {
        if (owner(i, cluster.size()) != r) continue;
        remote[todo[i]] = std::make_unique<TrainedMethod>();
        remote_bytes[todo[i]] = std::string(decode_model(in, *remote[todo[i]]));
      }
    }
    ByteWriter w;
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      const LayoutUnit& u = units[jobs[j].unit];
      const TrainedMethod* here = u.trained[jobs[j].method].get();  // found, or trained here
      const std::string bytes = here ? serialize_model(here->model, hash_of(jobs[j])) : remote_bytes[j];
      encode_model(w, here ? *here : *remote[j], bytes);
      if (!options.out_dir.empty() && !(here && here->seconds.reused)) {
        fs::create_directories(options.out_dir + "/models");
        write_file_atomic(model_path(options.out_dir + "/models", *u.layout, spec_of(jobs[j]).name, u.scenario.seed),
                          bytes);
      }
    }
    return w.data();
  });

  ByteReader in(all);
  for (const ModelJob& j : jobs) {
    LayoutUnit& u = units[j.unit];
    auto t = std::make_unique<TrainedMethod>();
    const std::string_view b = decode_model(in, *t);
    if (u.trained[j.method]) continue;  // found or trained on this rank
    t->model = deserialize_model(b, u.layout->name + "/" + spec_of(j).name, hash_of(j));
    u.trained[j.method] = std::move(t);
  }
}

// Empty runs of every method of one unit, for its n test episodes.
std::vector<MethodRun> unit_runs(const LayoutUnit& u) {
  std::vector<MethodRun> runs(u.scenario.methods.size());
  for (std::size_t m = 0; m < runs.size(); ++m) {
    runs[m].seed = u.scenario.seed;
    runs[m].layout = u.layout->name;
    runs[m].method = u.scenario.methods[m];
    runs[m].episodes.resize(static_cast<std::size_t>(u.scenario.domain_shift.test_environments));
  }
  return runs;
}

// Test episodes `ks` of one unit, every method on each, into their slots of `runs`.
void test_unit(const LayoutUnit& u, const std::vector<std::size_t>& ks, const RunOptions& options,
               std::vector<MethodRun>& runs) {
  const Scenario& s = u.scenario;
  const LayoutDef& layout = *u.layout;
  const std::uint64_t seed = layout_seed(s, layout);
  const std::size_t methods = s.methods.size();
  const int steps = s.episode.steps;
  ProgressBar bar(layout.name + " seed " + std::to_string(s.seed) + " test episodes", ks.size());
  parallel_for(ks.size(), options.threads, [&](std::size_t i) {
    const std::size_t k = ks[i];
    const Environment env = u.envs->test(static_cast<int>(k));
    const auto maps = candidate_localizers(s, *u.envs, seed, static_cast<int>(k));
    for (std::size_t m = 0; m < methods; ++m) {
      const MethodSpec& spec = method_spec(s.methods[m]);
      const std::unique_ptr<Planner> planner = test_planner(s, spec, u.trained[m].get());
      EpisodeOutcome& o = runs[m].episodes[k];
      const EpisodeTrace trace =
          play_test_episode(s, layout, env, maps, *planner, spec.name, seed, k, o.localized, nullptr);
      o.poles = trace.pole_count;
      for (int t = 0; t <= steps; ++t) o.detected.push_back(trace.steps[static_cast<std::size_t>(t)].detected);
    }
  }, &bar);
  bar.finish();
}

// Episodes `ks` of every method, as they travel to rank 0.
std::string encode_episodes(const std::vector<MethodRun>& runs, const std::vector<std::size_t>& ks) {
  ByteWriter w;
  for (const std::size_t k : ks) {
    for (const MethodRun& r : runs) {
      const EpisodeOutcome& o = r.episodes[k];
      w.i32(o.poles);
      w.u32(static_cast<std::uint32_t>(o.detected.size()));
      for (std::size_t t = 0; t < o.detected.size(); ++t) {
        w.i32(o.detected[t]);
        w.u8(o.localized[t]);
      }
    }
  }
  return w.data();
}

void decode_episodes(const std::string& bytes, const std::vector<std::size_t>& ks, std::vector<MethodRun>& runs) {
  ByteReader in(bytes);
  for (const std::size_t k : ks) {
    for (MethodRun& r : runs) {
      EpisodeOutcome& o = r.episodes[k];
      o.poles = in.i32();
      const std::uint32_t n = in.u32();
      for (std::uint32_t t = 0; t < n; ++t) {
        o.detected.push_back(in.i32());
        o.localized.push_back(in.u8());
      }
    }
  }
}

}  // namespace

ExperimentResult run_experiment(const Scenario& s, const RunOptions& options) {
  const auto t_start = std::chrono::steady_clock::now();
  LocalCluster local;
  Cluster& cluster = options.cluster ? *options.cluster : local;
  ExperimentResult result;
  std::vector<LayoutUnit> units;
  for (int k = 0; k < s.seeds; ++k) {
    result.seeds.push_back(s.seed + static_cast<std::uint64_t>(k));
    for (const LayoutDef& layout : s.layouts) {
      LayoutUnit u;
      u.scenario = replicate_scenario(s, k);
      u.layout = &layout;
      u.envs.emplace(make_environment_set(u.scenario, layout));
      units.push_back(std::move(u));
    }
  }

  // Test stages already finished are read first (on rank 0, which alone keeps files):
  // their units need no models. Every rank learns which units are still to test.
  const bool keep = !options.out_dir.empty();
  std::vector<std::optional<std::vector<MethodRun>>> finished(units.size());
  const std::string pending_bytes = checked_broadcast(cluster, [&] {
    ByteWriter w;
    for (std::size_t i = 0; i < units.size(); ++i) {
      const LayoutUnit& u = units[i];
      const std::string path = stage_path(options, *u.layout, u.scenario.seed);
      if (keep && fs::exists(path)) {
        std::vector<MethodRun> runs(u.scenario.methods.size());
        for (std::size_t m = 0; m < runs.size(); ++m) {
          runs[m].seed = u.scenario.seed;
          runs[m].layout = u.layout->name;
          runs[m].method = u.scenario.methods[m];
        }
        const std::string why = decode_stage(read_file(path), stage_hash(u.scenario, *u.layout),
                                             u.scenario.domain_shift.test_environments, u.scenario.episode.steps, runs);
        if (why.empty()) {
          for (MethodRun& r : runs) r.seconds.reused = true;
          finished[i] = std::move(runs);
          continue;
        }
        std::fprintf(stderr, "amm: not reusing %s: %s\n", path.c_str(), why.c_str());
      }
      w.u32(static_cast<std::uint32_t>(i));
    }
    return w.data();
  });

  // Models of the units still to test (loaded when finished, trained otherwise).
  std::vector<LayoutUnit> pending;
  std::vector<std::size_t> pending_index;
  ByteReader pending_reader(pending_bytes);
  while (pending_reader.remaining() > 0) {
    pending_index.push_back(pending_reader.u32());
    pending.push_back(std::move(units[pending_index.back()]));
  }
  if (cluster.size() == 1) {
    obtain_models(pending, model_jobs(pending), options);
  } else {
    obtain_models_across(cluster, pending, options);
  }

  // Test episodes: episode k of the p-th pending unit is the (n_0 + ... + n_{p-1} + k)-th
  // of the run, done by its owner(); rank 0 collects each unit's and writes its stage.
  std::size_t first_episode = 0;
  for (std::size_t p = 0; p < pending.size(); ++p) {
    LayoutUnit& u = pending[p];
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t n = static_cast<std::size_t>(u.scenario.domain_shift.test_environments);
    const auto share = [&](int rank) {
      std::vector<std::size_t> ks;
      for (std::size_t k = 0; k < n; ++k) {
        if (owner(first_episode + k, cluster.size()) == rank) ks.push_back(k);
      }
      return ks;
    };
    first_episode += n;
    std::vector<MethodRun> runs = unit_runs(u);
    const std::vector<std::string> shards = checked_gather(cluster, [&] {
      const std::vector<std::size_t> mine = share(cluster.rank());
      test_unit(u, mine, options, runs);
      return cluster.root() ? std::string() : encode_episodes(runs, mine);
    });
    for (int r = 1; r < static_cast<int>(shards.size()); ++r) {
      decode_episodes(shards[static_cast<std::size_t>(r)], share(r), runs);
    }
    const double test_seconds = seconds_since(t0);
    for (std::size_t m = 0; m < runs.size(); ++m) {
      runs[m].seconds.test = test_seconds;
      if (const TrainedMethod* t = u.trained[m].get()) {
        runs[m].seconds.explore = t->seconds.explore;
        runs[m].seconds.cluster = t->seconds.cluster;
        runs[m].seconds.train = t->seconds.train;
        runs[m].seconds.reused = t->seconds.reused;
        runs[m].model_items = t->items;
        runs[m].model_bytes = t->bytes;
        runs[m].train_steps = t->train_steps;
      }
    }
    checked_broadcast(cluster, [&] {
      if (keep) {
        fs::create_directories(options.out_dir + "/stages");
        write_file_atomic(stage_path(options, *u.layout, u.scenario.seed),
                          encode_stage(stage_hash(u.scenario, *u.layout), runs));
      }
      return std::string();
    });
    finished[pending_index[p]] = std::move(runs);
    u.trained.clear();  // free the memories
  }

  // Only rank 0 has every episode: the others return the replicate seeds alone.
  if (!cluster.root()) return result;
  for (std::size_t i = 0; i < finished.size(); ++i) {
    for (MethodRun& r : *finished[i]) result.runs.push_back(std::move(r));
  }
  aggregate(s, result, options.threads);
  result.total_seconds = seconds_since(t_start);
  return result;
}

EpisodeRecord record_test_episode(const Scenario& s, const LayoutDef& layout, const std::string& method, int k,
                                  const RunOptions& options) {
  const EnvironmentSet envs = make_environment_set(s, layout);
  const std::uint64_t seed = layout_seed(s, layout);
  const MethodSpec& spec = method_spec(method);
  std::unique_ptr<TrainedMethod> trained;
  if (spec.learned) trained = std::make_unique<TrainedMethod>(obtain_model(s, layout, spec, envs, options));
  const std::unique_ptr<Planner> planner = test_planner(s, spec, trained.get());
  EpisodeRecord record;
  record.layout = layout.name;
  record.method = method;
  record.test_index = k;
  const Environment env = envs.test(k);
  record.map = env.map;
  const auto maps = candidate_localizers(s, envs, seed, k);
  std::vector<std::uint8_t> localized;
  play_test_episode(s, layout, env, maps, *planner, method, seed, static_cast<std::size_t>(k), localized, &record);
  return record;
}

TrainedModelInfo train_and_save(const Scenario& s, const LayoutDef& layout, const std::string& method,
                                const std::string& path, const RunOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const EnvironmentSet envs = make_environment_set(s, layout);
  RunOptions fresh = options;
  fresh.out_dir.clear();
  fresh.models_dir.clear();
  const TrainedMethod trained = obtain_model(s, layout, method_spec(method), envs, fresh);
  save_model(path, trained.model, model_hash(s, layout, method));
  return {trained.model.planner->memory().items(), trained.model.planner->memory().bytes(), trained.train_steps,
          seconds_since(t0)};
}

std::vector<double> MethodRun::detected_pct() const {
  std::vector<double> out;
  if (episodes.empty()) return out;
  out.assign(episodes.front().detected.size(), 0.0);
  for (const EpisodeOutcome& o : episodes) {
    for (std::size_t t = 0; t < out.size(); ++t) out[t] += o.detected_pct(t);
  }
  for (double& v : out) v /= static_cast<double>(episodes.size());
  return out;
}

std::vector<double> MethodRun::localization_pct() const {
  std::vector<double> out;
  if (episodes.empty()) return out;
  out.assign(episodes.front().localized.size(), 0.0);
  for (const EpisodeOutcome& o : episodes) {
    for (std::size_t t = 0; t < out.size(); ++t) out[t] += o.localized[t];
  }
  for (double& v : out) v = 100.0 * v / static_cast<double>(episodes.size());
  return out;
}

std::vector<double> MethodRun::localized_ever_pct() const {
  std::vector<double> out;
  if (episodes.empty()) return out;
  out.assign(episodes.front().localized.size(), 0.0);
  for (const EpisodeOutcome& o : episodes) {
    bool ever = false;
    for (std::size_t t = 0; t < out.size(); ++t) {
      ever = ever || o.localized[t];
      out[t] += ever;
    }
  }
  for (double& v : out) v = 100.0 * v / static_cast<double>(episodes.size());
  return out;
}

std::vector<std::string> comparison_baselines(const Scenario& s) {
  std::vector<std::string> out;
  if (std::find(s.methods.begin(), s.methods.end(), "random") != s.methods.end()) out.push_back("random");
  for (const std::string& b : s.output.baselines) {
    if (std::find(out.begin(), out.end(), b) == out.end()) out.push_back(b);
  }
  return out;
}

namespace {

// Per-step means over replicates with their t intervals.
void interval_series(const std::vector<std::vector<double>>& per_seed, std::vector<double>& mean,
                     std::vector<double>& lo, std::vector<double>& hi) {
  mean.clear();
  lo.clear();
  hi.clear();
  if (per_seed.empty()) return;
  const std::size_t steps = per_seed.front().size();
  std::vector<double> v(per_seed.size());
  for (std::size_t t = 0; t < steps; ++t) {
    for (std::size_t k = 0; k < per_seed.size(); ++k) v[k] = per_seed[k][t];
    const Interval i = t_interval(v);
    mean.push_back(i.mean);
    lo.push_back(i.lo);
    hi.push_back(i.hi);
  }
}

// An episode's value of a metric over a window (docs/DESIGN.md, "Statistics").
double episode_value(const EpisodeOutcome& o, const std::string& metric, const std::string& window) {
  const std::size_t n = o.detected.size();
  const auto at = [&](std::size_t t) { return metric == "detected" ? o.detected_pct(t) : 100.0 * o.localized[t]; };
  if (window == "final") return at(n - 1);
  double sum = 0;
  for (std::size_t t = 0; t < n; ++t) sum += at(t);
  return sum / static_cast<double>(n);
}

const MethodRun& run_at(const Scenario& s, const ExperimentResult& r, std::size_t k, std::size_t l, std::size_t m) {
  return r.runs[(k * s.layouts.size() + l) * s.methods.size() + m];
}

}  // namespace

void aggregate(const Scenario& s, ExperimentResult& r, int threads) {
  const std::size_t seeds = r.seeds.size(), layouts = s.layouts.size(), methods = s.methods.size();
  if (r.runs.size() != seeds * layouts * methods) throw std::logic_error("aggregate: runs do not match the scenario");
  r.curves.clear();
  for (std::size_t l = 0; l < layouts; ++l) {
    for (std::size_t m = 0; m < methods; ++m) {
      MethodCurve c;
      c.layout = s.layouts[l].name;
      c.method = s.methods[m];
      std::vector<std::vector<double>> det, loc, ever;
      c.seconds.reused = true;
      for (std::size_t k = 0; k < seeds; ++k) {
        const MethodRun& run = run_at(s, r, k, l, m);
        det.push_back(run.detected_pct());
        loc.push_back(run.localization_pct());
        ever.push_back(run.localized_ever_pct());
        c.seconds.explore += run.seconds.explore;
        c.seconds.cluster += run.seconds.cluster;
        c.seconds.train += run.seconds.train;
        c.seconds.test += run.seconds.test;
        c.seconds.reused = c.seconds.reused && run.seconds.reused;
      }
      interval_series(det, c.detected_pct, c.detected_lo, c.detected_hi);
      interval_series(loc, c.localization_pct, c.localization_lo, c.localization_hi);
      interval_series(ever, c.localized_ever_pct, c.localized_ever_lo, c.localized_ever_hi);
      const MethodRun& first = run_at(s, r, 0, l, m);
      c.model_items = first.model_items;
      c.model_bytes = first.model_bytes;
      c.train_steps = first.train_steps;
      r.curves.push_back(std::move(c));
    }
  }

  // Paired comparisons, each from its own bootstrap stream (any thread count, same bytes).
  r.comparisons.clear();
  std::vector<std::array<std::size_t, 2>> pairs;  // (layout, method) x baseline index
  const std::vector<std::string> baselines = comparison_baselines(s);
  for (std::size_t l = 0; l < layouts; ++l) {
    for (const std::string& b : baselines) {
      const std::size_t bi = static_cast<std::size_t>(std::find(s.methods.begin(), s.methods.end(), b) - s.methods.begin());
      for (std::size_t m = 0; m < methods; ++m) {
        if (m == bi) continue;
        for (const char* metric : {"detected", "localization"}) {
          for (const char* window : {"final", "mean"}) {
            Comparison c;
            c.layout = s.layouts[l].name;
            c.method = s.methods[m];
            c.baseline = b;
            c.metric = metric;
            c.window = window;
            r.comparisons.push_back(c);
            pairs.push_back({l * methods + m, l * methods + bi});
          }
        }
      }
    }
  }
  parallel_for(r.comparisons.size(), threads, [&](std::size_t i) {
    Comparison& c = r.comparisons[i];
    const std::size_t l = pairs[i][0] / methods, m = pairs[i][0] % methods, b = pairs[i][1] % methods;
    std::vector<std::vector<double>> d(seeds);
    for (std::size_t k = 0; k < seeds; ++k) {
      const MethodRun& a = run_at(s, r, k, l, m);
      const MethodRun& z = run_at(s, r, k, l, b);
      for (std::size_t e = 0; e < a.episodes.size(); ++e) {
        d[k].push_back(episode_value(a.episodes[e], c.metric, c.window) -
                       episode_value(z.episodes[e], c.metric, c.window));
      }
    }
    if (d.front().empty()) return;
    Rng rng = Rng::stream(s.seed, "bootstrap/" + c.layout + "/" + c.method + "/" + c.baseline + "/" + c.metric + "/" + c.window, 0);
    const Interval iv = paired_bootstrap(d, s.output.bootstrap_resamples, rng);
    c.diff = iv.mean;
    c.lo = iv.lo;
    c.hi = iv.hi;
  });
}

std::string curves_csv(const ExperimentResult& r) {
  std::string out = "layout,method,step,detected_pct,localization_pct,detected_lo,detected_hi,localization_lo,localization_hi\n";
  for (const MethodCurve& c : r.curves) {
    for (std::size_t t = 0; t < c.detected_pct.size(); ++t) {
      out += c.layout + ',' + c.method + ',' + std::to_string(t) + ',' + format_fixed(c.detected_pct[t]) + ',' +
             format_fixed(c.localization_pct[t]) + ',' + format_fixed(c.detected_lo[t]) + ',' +
             format_fixed(c.detected_hi[t]) + ',' + format_fixed(c.localization_lo[t]) + ',' +
             format_fixed(c.localization_hi[t]) + '\n';
    }
  }
  return out;
}

std::string curves_by_seed_csv(const ExperimentResult& r) {
  std::string out = "seed,layout,method,step,detected_pct,localization_pct,localized_ever_pct\n";
  for (const MethodRun& run : r.runs) {
    const std::vector<double> det = run.detected_pct(), loc = run.localization_pct(), ever = run.localized_ever_pct();
    for (std::size_t t = 0; t < det.size(); ++t) {
      out += std::to_string(run.seed) + ',' + run.layout + ',' + run.method + ',' + std::to_string(t) + ',' +
             format_fixed(det[t]) + ',' + format_fixed(loc[t]) + ',' + format_fixed(ever[t]) + '\n';
    }
  }
  return out;
}

std::string comparisons_csv(const ExperimentResult& r) {
  std::string out = "layout,method,baseline,metric,window,diff,lo,hi\n";
  for (const Comparison& c : r.comparisons) {
    out += c.layout + ',' + c.method + ',' + c.baseline + ',' + c.metric + ',' + c.window + ',' + format_fixed(c.diff) +
           ',' + format_fixed(c.lo) + ',' + format_fixed(c.hi) + '\n';
  }
  return out;
}

namespace {

// The mean over steps of each replicate's curve, as an interval over replicates.
Interval mean_over_steps(const Scenario& s, const ExperimentResult& r, std::size_t l, std::size_t m,
                         std::vector<double> (MethodRun::*series)() const) {
  std::vector<double> v;
  for (std::size_t k = 0; k < r.seeds.size(); ++k) v.push_back(mean_of((run_at(s, r, k, l, m).*series)()));
  return t_interval(v);
}

std::string json_interval(const char* key, double mean, double lo, double hi) {
  return std::string("\"") + key + "\": " + format_fixed(mean) + ", \"" + key + "_lo\": " + format_fixed(lo) + ", \"" +
         key + "_hi\": " + format_fixed(hi);
}

}  // namespace

std::string summary_json(const Scenario& s, const ExperimentResult& r, bool with_seconds) {
  std::ostringstream out;
  out << "{\n  \"scenario\": \"" << json_escape(s.name) << "\",\n  \"seed\": " << s.seed << ",\n  \"seeds\": [";
  for (std::size_t k = 0; k < r.seeds.size(); ++k) out << (k ? ", " : "") << r.seeds[k];
  out << "],\n  \"steps\": " << s.episode.steps << ",\n  \"train_environments\": " << s.domain_shift.train_environments
      << ",\n  \"test_environments\": " << s.domain_shift.test_environments
      << ",\n  \"confidence\": 0.95,\n  \"results\": [";
  const std::size_t methods = s.methods.size();
  for (std::size_t i = 0; i < r.curves.size(); ++i) {
    const MethodCurve& c = r.curves[i];
    const std::size_t l = i / methods, m = i % methods;
    const Interval dm = mean_over_steps(s, r, l, m, &MethodRun::detected_pct);
    const Interval lm = mean_over_steps(s, r, l, m, &MethodRun::localization_pct);
    out << (i ? "," : "") << "\n    {\"layout\": \"" << json_escape(c.layout) << "\", \"method\": \""
        << json_escape(c.method) << "\", \"reference\": " << (method_spec(c.method).reference ? "true" : "false")
        << ", " << json_interval("detected_pct_final", c.detected_pct.back(), c.detected_lo.back(), c.detected_hi.back())
        << ", " << json_interval("detected_pct_mean", dm.mean, dm.lo, dm.hi) << ", "
        << json_interval("localization_pct_final", c.localization_pct.back(), c.localization_lo.back(),
                         c.localization_hi.back())
        << ", " << json_interval("localization_pct_mean", lm.mean, lm.lo, lm.hi) << ", "
        << json_interval("localized_ever_pct_final", c.localized_ever_pct.back(), c.localized_ever_lo.back(),
                         c.localized_ever_hi.back())
        << ", \"model_items\": " << c.model_items << ", \"model_bytes\": " << c.model_bytes
        << ", \"train_steps\": " << c.train_steps;
    if (with_seconds) {
      out << ", \"seconds\": {\"explore\": " << format_fixed(c.seconds.explore, 3)
          << ", \"cluster\": " << format_fixed(c.seconds.cluster, 3) << ", \"train\": " << format_fixed(c.seconds.train, 3)
          << ", \"test_layout\": " << format_fixed(c.seconds.test, 3)
          << ", \"reused\": " << (c.seconds.reused ? "true" : "false") << "}";
    }
    out << "}";
  }
  out << "\n  ],\n  \"comparisons\": [";
  for (std::size_t i = 0; i < r.comparisons.size(); ++i) {
    const Comparison& c = r.comparisons[i];
    out << (i ? "," : "") << "\n    {\"layout\": \"" << json_escape(c.layout) << "\", \"method\": \""
        << json_escape(c.method) << "\", \"baseline\": \"" << json_escape(c.baseline) << "\", \"metric\": \""
        << c.metric << "\", \"window\": \"" << c.window << "\", \"diff\": " << format_fixed(c.diff)
        << ", \"lo\": " << format_fixed(c.lo) << ", \"hi\": " << format_fixed(c.hi) << "}";
  }
  out << "\n  ]";
  if (with_seconds) out << ",\n  \"seconds_total\": " << format_fixed(r.total_seconds, 3);
  out << "\n}\n";
  return out.str();
}

std::string results_table(const ExperimentResult& r) {
  std::string out;
  char buf[256];
  std::snprintf(buf, sizeof buf, "  %-12s %-20s %-26s %-26s\n", "layout", "method", "detected % (t=T) [95% CI]",
                "localized % (t=T) [95% CI]");
  out += buf;
  for (const MethodCurve& c : r.curves) {
    std::snprintf(buf, sizeof buf, "  %-12s %-20s %6.2f [%6.2f, %6.2f]     %6.2f [%6.2f, %6.2f]\n", c.layout.c_str(),
                  c.method.c_str(), c.detected_pct.back(), c.detected_lo.back(), c.detected_hi.back(),
                  c.localization_pct.back(), c.localization_lo.back(), c.localization_hi.back());
    out += buf;
  }
  bool header = false;
  for (const Comparison& c : r.comparisons) {
    if (c.window != "final") continue;
    if (!header) {
      out += "  paired differences at t=T, method - baseline [95% bootstrap CI] (* excludes 0):\n";
      header = true;
    }
    const bool sig = c.lo > 0 || c.hi < 0;
    std::snprintf(buf, sizeof buf, "  %-12s %-20s - %-14s %-12s %+7.2f [%+7.2f, %+7.2f]%s\n", c.layout.c_str(),
                  c.method.c_str(), c.baseline.c_str(), c.metric.c_str(), c.diff, c.lo, c.hi, sig ? " *" : "");
    out += buf;
  }
  return out;
}

void write_outputs(const std::string& dir, const Scenario& s, const ExperimentResult& r) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError("cannot create " + dir + ": " + ec.message());
  write_file_atomic(dir + "/scenario.yaml", to_yaml(s));
  write_file_atomic(dir + "/curves.csv", curves_csv(r));
  write_file_atomic(dir + "/curves_by_seed.csv", curves_by_seed_csv(r));
  write_file_atomic(dir + "/comparisons.csv", comparisons_csv(r));
  write_file_atomic(dir + "/summary.json", summary_json(s, r));
}

}  // namespace amm
