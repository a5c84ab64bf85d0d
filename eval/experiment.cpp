#include "eval/experiment.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "agent/model.h"
#include "agent/training.h"
#include "core/atomic_file.h"
#include "core/binary_io.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "core/text.h"
#include "eval/episode_record.h"
#include "eval/method.h"
#include "eval/ransac_localizer.h"
#include "eval/step_localizer.h"

namespace amm {

namespace {

namespace fs = std::filesystem;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string hex(std::uint64_t v) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

// The scenario reduced to what one layout's results depend on.
Scenario reduced(const Scenario& s, const LayoutDef& layout) {
  Scenario r = s;
  r.name = "stage";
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
};

std::string model_path(const std::string& dir, const LayoutDef& layout, const std::string& method) {
  return dir + "/" + layout.name + "__" + method + ".ammmodel";
}

TrainedMethod obtain_model(const Scenario& s, const LayoutDef& layout, const MethodSpec& spec,
                           const EnvironmentSet& envs, const RunOptions& options) {
  const std::uint64_t hash = model_hash(s, layout, spec.name);
  TrainedMethod out;
  std::vector<std::string> candidates;
  if (!options.models_dir.empty()) candidates.push_back(model_path(options.models_dir, layout, spec.name));
  if (!options.out_dir.empty()) candidates.push_back(model_path(options.out_dir + "/models", layout, spec.name));
  for (const std::string& path : candidates) {
    if (!fs::exists(path)) continue;
    try {
      const ModelExpectation expect = model_expectation(s, spec.name);
      out.model = load_model(path, hash, &expect);
      out.seconds.reused = true;
      return out;
    } catch (const ModelError& e) {
      // A stale model (another scenario) is retrained; a damaged one too, said aloud.
      std::fprintf(stderr, "amm: not reusing %s: %s\n", path.c_str(), e.what());
    }
  }

  const std::uint64_t seed = layout_seed(s, layout) ^ hash_name(spec.name);
  const EpisodeSetup setup = method_setup(s, layout, spec.name);
  const std::string label = layout.name + "/" + spec.name;
  auto t0 = std::chrono::steady_clock::now();
  out.model.method = spec.name;
  out.model.ics = spec.ics;
  if (spec.state == StateKind::Rrf) {
    std::vector<std::uint64_t> codes;
    {
      ProgressBar bar(label + " explore", static_cast<std::size_t>(envs.def().train_environments));
      codes = collect_descriptors(envs, setup, seed, options.threads, &bar);
      bar.finish();
    }
    out.seconds.explore = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    ProgressBar bar(label + " place classes", static_cast<std::size_t>(s.vpr.iterations));
    Rng rng = Rng::stream(seed, "place-classes", 0);
    PlaceClasses classes = build_place_classes(codes, s.vpr, rng, options.threads, nullptr, &bar);
    bar.finish();
    out.model.recognizer = std::make_unique<KMeansPlaceRecognizer>(std::move(classes));
    out.seconds.cluster = seconds_since(t0);
  }
  t0 = std::chrono::steady_clock::now();
  const ActionSet actions(setup.actions);
  out.model.planner = std::make_unique<NnqlPlanner>(spec.name, s.nnql, spec.state, actions.size(),
                                                    out.model.recognizer.get(), s.rrf);
  {
    ProgressBar bar(label + " Q-learning",
                    static_cast<std::size_t>(envs.def().train_environments) * static_cast<std::size_t>(s.nnql.epochs));
    const TrainingStats stats = train_q(*out.model.planner, envs, setup, seed, s.nnql.epochs, &bar);
    bar.finish();
    out.train_steps = stats.steps;
  }
  out.seconds.train = seconds_since(t0);
  if (!options.out_dir.empty()) {
    fs::create_directories(options.out_dir + "/models");
    save_model(model_path(options.out_dir + "/models", layout, spec.name), out.model, hash);
  }
  return out;
}

// Stage files: the test curves of one layout, exact doubles, behind a hash line.
std::string stage_path(const RunOptions& o, const LayoutDef& layout) {
  return o.out_dir + "/stages/" + layout.name + ".test.csv";
}

std::string encode_stage(std::uint64_t hash, const std::vector<MethodCurve>& curves) {
  std::ostringstream out;
  out << "# amm test stage " << hex(hash) << "\n";
  char buf[64];
  for (const MethodCurve& c : curves) {
    out << c.method << ',' << c.detected_pct.size();
    for (double v : c.detected_pct) {
      std::snprintf(buf, sizeof buf, ",%a", v);
      out << buf;
    }
    for (double v : c.localization_pct) {
      std::snprintf(buf, sizeof buf, ",%a", v);
      out << buf;
    }
    out << '\n';
  }
  return out.str();
}

bool decode_stage(const std::string& text, std::uint64_t hash, std::vector<MethodCurve>& curves) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || line != "# amm test stage " + hex(hash)) return false;
  for (MethodCurve& c : curves) {
    if (!std::getline(in, line)) return false;
    const auto f = split(line, ',');
    if (f.size() < 2 || f[0] != c.method) return false;
    const auto n = parse_int(f[1]);
    if (!n || f.size() != 2 + 2 * static_cast<std::size_t>(*n)) return false;
    c.detected_pct.clear();
    c.localization_pct.clear();
    for (std::size_t i = 0; i < 2 * static_cast<std::size_t>(*n); ++i) {
      const double v = std::strtod(std::string(f[2 + i]).c_str(), nullptr);
      (i < static_cast<std::size_t>(*n) ? c.detected_pct : c.localization_pct).push_back(v);
    }
  }
  return true;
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
  return fnv1a64(to_yaml(r));
}

ExperimentResult run_experiment(const Scenario& s, const RunOptions& options) {
  const auto t_start = std::chrono::steady_clock::now();
  ExperimentResult result;
  const int steps = s.episode.steps;
  for (const LayoutDef& layout : s.layouts) {
    const EnvironmentSet envs = make_environment_set(s, layout);
    const std::uint64_t seed = layout_seed(s, layout);
    const std::size_t methods = s.methods.size();
    std::vector<MethodCurve> curves(methods);
    for (std::size_t m = 0; m < methods; ++m) curves[m] = MethodCurve{layout.name, s.methods[m], {}, {}, {}, 0, 0, 0};

    // Training, method by method.
    std::vector<std::unique_ptr<TrainedMethod>> trained(methods);
    for (std::size_t m = 0; m < methods; ++m) {
      const MethodSpec& spec = method_spec(s.methods[m]);
      if (!spec.learned) continue;
      trained[m] = std::make_unique<TrainedMethod>(obtain_model(s, layout, spec, envs, options));
      curves[m].seconds = trained[m]->seconds;
      curves[m].train_steps = trained[m]->train_steps;
      curves[m].model_items = trained[m]->model.planner->memory().items();
      curves[m].model_bytes = trained[m]->model.planner->memory().bytes();
    }

    // Test episodes: every method on every test environment, localized at every step.
    const std::uint64_t hash = stage_hash(s, layout);
    const bool keep = !options.out_dir.empty();
    if (keep && fs::exists(stage_path(options, layout)) &&
        decode_stage(read_file(stage_path(options, layout)), hash, curves)) {
      for (MethodCurve& c : curves) c.seconds.reused = c.seconds.reused || !trained.empty();
      result.curves.insert(result.curves.end(), curves.begin(), curves.end());
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const int n = s.domain_shift.test_environments;
    // detected[m][k][t], localized[m][k][t]
    std::vector<std::vector<std::vector<double>>> detected(methods, std::vector<std::vector<double>>(static_cast<std::size_t>(n)));
    std::vector<std::vector<std::vector<std::uint8_t>>> localized(methods, std::vector<std::vector<std::uint8_t>>(static_cast<std::size_t>(n)));
    {
      ProgressBar bar(layout.name + " test episodes", static_cast<std::size_t>(n));
      parallel_for(static_cast<std::size_t>(n), options.threads, [&](std::size_t k) {
        const Environment env = envs.test(static_cast<int>(k));
        const auto maps = candidate_localizers(s, envs, seed, static_cast<int>(k));
        for (std::size_t m = 0; m < methods; ++m) {
          const std::string& method = s.methods[m];
          std::unique_ptr<Planner> planner;
          if (trained[m]) {
            planner = trained[m]->model.planner->test_copy();
          } else {
            planner = std::make_unique<RandomPlanner>();
          }
          const EpisodeTrace trace =
              play_test_episode(s, layout, env, maps, *planner, method, seed, k, localized[m][k], nullptr);
          for (int t = 0; t <= steps; ++t) detected[m][k].push_back(trace.detected_pct(t));
        }
      }, &bar);
      bar.finish();
    }
    const double test_seconds = seconds_since(t0);
    for (std::size_t m = 0; m < methods; ++m) {
      MethodCurve& c = curves[m];
      c.detected_pct.assign(static_cast<std::size_t>(steps) + 1, 0.0);
      c.localization_pct.assign(static_cast<std::size_t>(steps) + 1, 0.0);
      for (int k = 0; k < n; ++k) {
        for (int t = 0; t <= steps; ++t) {
          c.detected_pct[static_cast<std::size_t>(t)] += detected[m][static_cast<std::size_t>(k)][static_cast<std::size_t>(t)];
          c.localization_pct[static_cast<std::size_t>(t)] += localized[m][static_cast<std::size_t>(k)][static_cast<std::size_t>(t)];
        }
      }
      for (double& v : c.detected_pct) v /= n;
      for (double& v : c.localization_pct) v = 100.0 * v / n;
      c.seconds.test = test_seconds;
    }
    if (keep) {
      fs::create_directories(options.out_dir + "/stages");
      write_file_atomic(stage_path(options, layout), encode_stage(hash, curves));
    }
    result.curves.insert(result.curves.end(), curves.begin(), curves.end());
  }
  result.total_seconds = seconds_since(t_start);
  return result;
}

EpisodeRecord record_test_episode(const Scenario& s, const LayoutDef& layout, const std::string& method, int k,
                                  const RunOptions& options) {
  const EnvironmentSet envs = make_environment_set(s, layout);
  const std::uint64_t seed = layout_seed(s, layout);
  const MethodSpec& spec = method_spec(method);
  std::unique_ptr<TrainedMethod> trained;
  std::unique_ptr<Planner> planner;
  if (spec.learned) {
    trained = std::make_unique<TrainedMethod>(obtain_model(s, layout, spec, envs, options));
    planner = trained->model.planner->test_copy();
  } else {
    planner = std::make_unique<RandomPlanner>();
  }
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

std::string curves_csv(const ExperimentResult& r) {
  std::ostringstream out;
  out << "layout,method,step,detected_pct,localization_pct\n";
  for (const MethodCurve& c : r.curves) {
    for (std::size_t t = 0; t < c.detected_pct.size(); ++t) {
      out << c.layout << ',' << c.method << ',' << t << ',' << format_fixed(c.detected_pct[t]) << ',';
      if (t < c.localization_pct.size()) out << format_fixed(c.localization_pct[t]);
      out << '\n';
    }
  }
  return out.str();
}

namespace {
std::string json_number_or_null(const std::vector<double>& v, bool last) {
  if (v.empty()) return "null";
  if (last) return format_fixed(v.back());
  double sum = 0;
  for (double x : v) sum += x;
  return format_fixed(sum / static_cast<double>(v.size()));
}
}  // namespace

std::string summary_json(const Scenario& s, const ExperimentResult& r) {
  std::ostringstream out;
  out << "{\n  \"scenario\": \"" << json_escape(s.name) << "\",\n  \"seed\": " << s.seed
      << ",\n  \"steps\": " << s.episode.steps << ",\n  \"train_environments\": " << s.domain_shift.train_environments
      << ",\n  \"test_environments\": " << s.domain_shift.test_environments << ",\n  \"results\": [";
  for (std::size_t i = 0; i < r.curves.size(); ++i) {
    const MethodCurve& c = r.curves[i];
    out << (i ? "," : "") << "\n    {\"layout\": \"" << json_escape(c.layout) << "\", \"method\": \""
        << json_escape(c.method) << "\", \"detected_pct_final\": " << json_number_or_null(c.detected_pct, true)
        << ", \"detected_pct_mean\": " << json_number_or_null(c.detected_pct, false)
        << ", \"localization_pct_final\": " << json_number_or_null(c.localization_pct, true)
        << ", \"localization_pct_mean\": " << json_number_or_null(c.localization_pct, false)
        << ", \"model_items\": " << c.model_items << ", \"model_bytes\": " << c.model_bytes
        << ", \"train_steps\": " << c.train_steps << ", \"seconds\": {\"explore\": " << format_fixed(c.seconds.explore, 3)
        << ", \"cluster\": " << format_fixed(c.seconds.cluster, 3) << ", \"train\": " << format_fixed(c.seconds.train, 3)
        << ", \"test_layout\": " << format_fixed(c.seconds.test, 3) << ", \"reused\": " << (c.seconds.reused ? "true" : "false")
        << "}}";
  }
  out << "\n  ],\n  \"seconds_total\": " << format_fixed(r.total_seconds, 3) << "\n}\n";
  return out.str();
}

void write_outputs(const std::string& dir, const Scenario& s, const ExperimentResult& r) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError("cannot create " + dir + ": " + ec.message());
  write_file_atomic(dir + "/scenario.yaml", to_yaml(s));
  write_file_atomic(dir + "/curves.csv", curves_csv(r));
  write_file_atomic(dir + "/summary.json", summary_json(s, r));
}

}  // namespace amm
