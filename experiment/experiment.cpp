#include "experiment/experiment.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>
#include <string_view>
#include <thread>

#include "cluster/executor.h"
#include "config/method.h"
#include "core/atomic_file.h"
#include "core/binary_io.h"
#include "core/cancel.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "core/statistics.h"
#include "core/text.h"
#include "episode/episode_record.h"
#include "experiment/models.h"
#include "experiment/stages.h"
#include "experiment/step_localizer.h"
#include "learning/model.h"
#include "learning/training.h"
#include "matching/ransac_localizer.h"

namespace amm {

using namespace runner_detail;

namespace {

namespace fs = std::filesystem;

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
                               const std::string& method, std::uint64_t seed, std::size_t k, EpisodeOutcome& outcome,
                               EpisodeRecord* record) {
  // A transfer NAME@LAYOUT draws NAME's streams: it differs from NAME by its model alone.
  const std::string& base = split_method(method).base;
  Rng start = Rng::stream(seed, "test-start", k);
  Rng rng = Rng::stream(seed, "test/" + base, k);
  StepLocalizer observer(maps, s.localization, Rng::stream(seed, "localize/" + base, k), outcome.localized, record);
  observer.set_motion_noise(s.robot.odometry);
  EpisodeTrace trace = run_episode(env.map, method_setup(s, layout, method), planner, start, rng, &observer);
  outcome.poles = trace.pole_count;
  outcome.detected.clear();
  outcome.position_error.clear();
  outcome.heading_error.clear();
  outcome.own_error.clear();
  for (std::size_t t = 0; t < trace.steps.size(); ++t) {
    outcome.detected.push_back(trace.steps[t].detected);
    const StepOutcome& o = observer.outcomes()[t];
    const bool on_prior = o.best_map == 0 && !o.tied;
    const Pose2& truth = trace.steps[t].pose;
    outcome.position_error.push_back(on_prior ? static_cast<float>((o.estimate.p - truth.p).norm()) : NAN);
    outcome.heading_error.push_back(
        on_prior ? static_cast<float>(std::fabs(rad2deg(wrap_angle(o.estimate.theta - truth.theta)))) : NAN);
    const Pose2 own = trace.steps.front().pose.compose(trace.steps[t].local);
    outcome.own_error.push_back(static_cast<float>((own.p - truth.p).norm()));
  }
  return trace;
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

std::vector<int> dummy_environments(const Scenario& s, const EnvironmentSet& envs, int own, Rng& rng) {
  const int n = envs.def().train_environments;
  const int want = std::min(s.localization.dummy_maps, n - 1);
  std::vector<int> ids{own};
  while (static_cast<int>(ids.size()) < 1 + want) {
    const int id = static_cast<int>(rng.below(static_cast<std::uint64_t>(n)));
    if (std::find(ids.begin(), ids.end(), id) == ids.end()) ids.push_back(id);
  }
  ids.erase(ids.begin());
  return ids;
}

std::vector<int> candidate_maps(const Scenario& s, const EnvironmentSet& envs, std::uint64_t seed, int k) {
  const int source = envs.test_source(k);
  Rng rng = Rng::stream(seed, "dummy-maps", static_cast<std::uint64_t>(k));
  std::vector<int> ids{source};
  const std::vector<int> dummies = dummy_environments(s, envs, source, rng);
  ids.insert(ids.end(), dummies.begin(), dummies.end());
  return ids;
}

EpisodeSetup method_setup(const Scenario& s, const LayoutDef& layout, const std::string& method) {
  return s.episode_setup(layout, method_spec(method).ics);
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
  return make_unlearned_planner(spec, s.reference);
}

// One (replicate, layout): its scenario, environments and the models its methods use.
struct LayoutUnit {
  Scenario scenario;  // the replicate's
  const LayoutDef* layout = nullptr;
  std::optional<EnvironmentSet> envs;
  std::vector<std::size_t> model;  // per method: its job in the run's model list (kNoModel: none)
  std::vector<std::size_t> todo;   // the methods still to test (indices into scenario.methods), ascending
};
constexpr std::size_t kNoModel = static_cast<std::size_t>(-1);

// A learned model: the registered method `method` trained on the environments of the
// units `units` (one: a transfer's is its source layout's unit of the same replicate, so
// a method and its transfers share one model; several: a cross-layout transfer's source
// layouts' units, in its order).
struct ModelJob {
  std::vector<std::size_t> units;
  std::string method;
};

// What trains job j's model: its units' layouts and environments.
ModelSource job_source(const std::vector<LayoutUnit>& units, const ModelJob& job) {
  ModelSource source;
  for (const std::size_t i : job.units) {
    source.layouts.push_back(units[i].layout);
    source.envs.push_back(&*units[i].envs);
  }
  return source;
}

// The models the methods still to test of `pending` (indices into units) need, each once;
// fills every pending unit's `model`. Units are replicate-major, `layouts` per replicate.
std::vector<ModelJob> model_jobs(std::vector<LayoutUnit>& units, const std::vector<std::size_t>& pending,
                                 std::size_t layouts) {
  std::vector<ModelJob> jobs;
  for (const std::size_t i : pending) {
    LayoutUnit& u = units[i];
    u.model.assign(u.scenario.methods.size(), kNoModel);
    for (const std::size_t m : u.todo) {
      const std::string& method = u.scenario.methods[m];
      if (!method_spec(method).learned) continue;
      ModelJob job{{}, split_method(method).base};
      for (const LayoutDef* source : training_layouts(u.scenario, *u.layout, method)) {
        std::size_t l = 0;
        while (u.scenario.layouts[l].name != source->name) ++l;
        job.units.push_back(i / layouts * layouts + l);
      }
      const auto same = [&](const ModelJob& j) { return j.units == job.units && j.method == job.method; };
      auto found = std::find_if(jobs.begin(), jobs.end(), same);
      if (found == jobs.end()) found = jobs.insert(jobs.end(), job);
      u.model[m] = static_cast<std::size_t>(found - jobs.begin());
    }
  }
  return jobs;
}

// Trains the models of `jobs` (indices `which` into them) into `models`, saving them in
// options' folders. Models are independent, so with more models than threads they train
// side by side, one thread each; otherwise one after another on all threads. Either way
// every byte is the same.
void train_models(const std::vector<LayoutUnit>& units, const std::vector<ModelJob>& jobs,
                  const std::vector<std::size_t>& which, std::vector<std::unique_ptr<TrainedMethod>>& models,
                  const RunOptions& options) {
  const int threads = resolve_threads(options.threads);
  const auto run = [&](std::size_t j, const RunOptions& o, bool progress) {
    const LayoutUnit& u = units[jobs[j].units[0]];
    models[j] = std::make_unique<TrainedMethod>(
        train_model(u.scenario, job_source(units, jobs[j]), method_spec(jobs[j].method), o, progress));
  };
  if (static_cast<int>(which.size()) < 2 || threads < 2) {
    for (const std::size_t j : which) run(j, options, true);
    return;
  }
  RunOptions one = options;
  one.threads = 1;
  ProgressBar bar("models (" + std::to_string(which.size()) + ", side by side)", which.size());
  parallel_for(
      which.size(), threads, [&](std::size_t i) { run(which[i], one, false); }, &bar);
  bar.finish();
}

// Test hook (tests/mpi/mpi_test.sh, mode interrupt): with AMM_TEST_HOLD_AFTER_STAGE set,
// rank 0 waits after writing a stage until it is interrupted (at most 10 minutes), so a
// Ctrl-C sent once a stage exists always finds the run half-finished, however loaded
// the machine is.
void hold_after_stage_for_tests() {
  if (!std::getenv("AMM_TEST_HOLD_AFTER_STAGE")) return;
  for (int i = 0; i < 60000 && !cancel_requested(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  throw_if_cancelled();
}

// An empty run of method m of one unit.
MethodRun empty_run(const LayoutUnit& u, std::size_t m) {
  MethodRun run;
  run.seed = u.scenario.seed;
  run.layout = u.layout->name;
  run.method = u.scenario.methods[m];
  return run;
}

// Empty runs of the methods still to test of one unit (in todo order), for its n test
// episodes.
std::vector<MethodRun> unit_runs(const LayoutUnit& u) {
  std::vector<MethodRun> runs;
  for (const std::size_t m : u.todo) {
    runs.push_back(empty_run(u, m));
    runs.back().episodes.resize(static_cast<std::size_t>(u.scenario.domain_shift.test_environments));
  }
  return runs;
}

// Test episodes `ks` of one unit, every method still to test on each, into their slots of
// `runs` (in todo order); each episode's wall time goes into its outcome.
void test_unit(const LayoutUnit& u, const std::vector<std::unique_ptr<TrainedMethod>>& models,
               const std::vector<std::size_t>& ks, const RunOptions& options, std::vector<MethodRun>& runs) {
  const Scenario& s = u.scenario;
  const LayoutDef& layout = *u.layout;
  const std::uint64_t seed = layout_seed(s, layout);
  ProgressBar bar(layout.name + " seed " + std::to_string(s.seed) + " test episodes", ks.size());
  parallel_for(
      ks.size(), options.threads,
      [&](std::size_t i) {
        const std::size_t k = ks[i];
        const Environment env = u.envs->test(static_cast<int>(k));
        const auto maps = candidate_localizers(s, *u.envs, seed, static_cast<int>(k));
        for (std::size_t j = 0; j < u.todo.size(); ++j) {
          const std::size_t m = u.todo[j];
          const auto t0 = std::chrono::steady_clock::now();
          const MethodSpec& spec = method_spec(s.methods[m]);
          const std::unique_ptr<Planner> planner =
              test_planner(s, spec, u.model[m] == kNoModel ? nullptr : models[u.model[m]].get());
          EpisodeOutcome& outcome = runs[j].episodes[k];
          play_test_episode(s, layout, env, maps, *planner, spec.name, seed, k, outcome, nullptr);
          outcome.seconds = seconds_since(t0);
        }
      },
      &bar);
  bar.finish();
}

// ---- The run as phases (docs/DESIGN.md, "Runs, stages, figures") --------------------
// Each phase hands its steps to the executor (cluster/executor.h), which alone knows how
// many processes share the run: one process calls the work directly, MPI ranks split it
// and send what the others need as bytes. Every rank runs every phase.

// What the phases of one run share. Every rank holds the same units, model jobs and
// lists of what is still to do; only rank 0's finished runs are complete.
struct RunState {
  RunState(const Scenario& scenario, const RunOptions& run_options, Executor& ex, ExperimentResult& out)
      : s(scenario), options(run_options), executor(ex), result(out) {}
  const Scenario& s;
  const RunOptions& options;
  Executor& executor;
  ExperimentResult& result;
  std::vector<LayoutUnit> units;         // replicate-major, then layouts in scenario order
  std::vector<std::size_t> unit_layout;  // layout index of each unit
  // Per unit and method, the finished run (every rank keeps the runs it tested).
  std::vector<std::vector<std::optional<MethodRun>>> finished;
  std::vector<std::size_t> pending;                    // the units with methods still to test, ascending
  std::vector<ModelJob> jobs;                          // the models their methods need
  std::vector<std::unique_ptr<TrainedMethod>> models;  // per job
  std::vector<int> uses;                               // per job: pending units still to test with it
};

// Every (replicate, layout) unit with its environments, on every rank.
void make_units(RunState& r) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < r.s.seeds; ++k) {
    r.result.seeds.push_back(r.s.seed + static_cast<std::uint64_t>(k));
    for (std::size_t l = 0; l < r.s.layouts.size(); ++l) {
      LayoutUnit u;
      u.scenario = replicate_scenario(r.s, k);
      u.layout = &r.s.layouts[l];
      u.envs.emplace(make_environment_set(u.scenario, *u.layout));
      r.units.push_back(std::move(u));
      r.unit_layout.push_back(l);
    }
  }
  r.finished.assign(r.units.size(), std::vector<std::optional<MethodRun>>(r.s.methods.size()));
  r.result.timing.environments = seconds_since(t0);
}

// Phase 1, find finished stages: rank 0 (which alone keeps files) reads the test stages
// already finished, one per (unit, method); methods with a finished stage need no model.
// A stage of the earlier format (every method of one unit in one file) is read when a
// method has no stage of its own, and its methods are kept as stages of their own. Every
// rank learns which methods of which units are still to test.
void find_finished_stages(RunState& r) {
  const auto t0 = std::chrono::steady_clock::now();
  const RunOptions& options = r.options;
  const bool keep = !options.out_dir.empty();
  const std::size_t methods = r.s.methods.size();
  r.executor.on_root(
      [&] {
        for (std::size_t i = 0; i < r.units.size(); ++i) {
          LayoutUnit& u = r.units[i];
          std::optional<StageExpectation> expect;
          const auto expectation = [&]() -> const StageExpectation& {
            if (!expect) expect = stage_expectation(u.scenario, &*u.envs);
            return *expect;
          };
          std::optional<std::vector<MethodRun>> legacy;  // the unit's v3 stage, once read
          std::vector<std::optional<MethodRun>>& finished = r.finished[i];
          RunTiming::Layout& lt = r.result.timing.layouts[r.unit_layout[i]];
          // A stage found elsewhere (a v3 stage's part, another run's folder): reused and
          // written into this run's folder as a v4 stage of its own.
          const auto adopt = [&](std::size_t m, const std::string& path, MethodRun& run) {
            run.seconds.reused = true;
            fs::create_directories(options.out_dir + "/stages");
            write_file_atomic(path, encode_stage(stage_hash(u.scenario, *u.layout, u.scenario.methods[m]), run));
            finished[m] = std::move(run);
            ++lt.stages_reused;
          };
          for (std::size_t m = 0; m < methods && keep; ++m) {
            const std::string& method = u.scenario.methods[m];
            const std::string path = stage_path(options, *u.layout, u.scenario.seed, method);
            if (fs::exists(path)) {
              MethodRun run = empty_run(u, m);
              const std::string why = read_stage(read_file(path), u.scenario, *u.layout, method, expectation(), run);
              if (why.empty()) {
                run.seconds.reused = true;
                finished[m] = std::move(run);
                ++lt.stages_reused;
                continue;
              }
              std::fprintf(stderr, "amm: not reusing %s: %s\n", path.c_str(), why.c_str());
            }
            if (!legacy) {
              legacy.emplace();
              const std::string old = legacy_stage_path(options, *u.layout, u.scenario.seed);
              if (fs::exists(old)) {
                const std::string why =
                    read_legacy_stage(read_file(old), u.scenario, *u.layout, expectation(), *legacy);
                if (!why.empty()) std::fprintf(stderr, "amm: not reusing %s: %s\n", old.c_str(), why.c_str());
              }
            }
            for (MethodRun& run : *legacy) {
              if (run.method != method || run.episodes.empty()) continue;
              adopt(m, path, run);
              break;
            }
            // Another run's stage of this method (a sweep's earlier points): taken when it
            // reads under this scenario's hash, else passed over without a word (another
            // scenario's stage is what such a folder mostly holds).
            for (std::size_t d = 0; d < options.stage_sources.size() && !finished[m]; ++d) {
              RunOptions there = options;
              there.out_dir = options.stage_sources[d];
              const std::string other = stage_path(there, *u.layout, u.scenario.seed, method);
              if (!fs::exists(other)) continue;
              MethodRun run = empty_run(u, m);
              if (read_stage(read_file(other), u.scenario, *u.layout, method, expectation(), run).empty()) {
                adopt(m, path, run);
              }
            }
          }
          for (std::size_t m = 0; m < methods; ++m) {
            if (!finished[m]) u.todo.push_back(m);
          }
          if (!u.todo.empty()) r.pending.push_back(i);
        }
      },
      [&] {
        ByteWriter w;
        for (const std::size_t i : r.pending) {
          w.u32(static_cast<std::uint32_t>(i));
          w.u32(static_cast<std::uint32_t>(r.units[i].todo.size()));
          for (const std::size_t m : r.units[i].todo) w.u32(static_cast<std::uint32_t>(m));
        }
        return w.data();
      },
      [&](std::string_view bytes) {
        ByteReader in(bytes);
        while (in.remaining() > 0) {
          r.pending.push_back(in.u32());
          LayoutUnit& u = r.units[r.pending.back()];
          const std::uint32_t n = in.u32();
          for (std::uint32_t j = 0; j < n; ++j) u.todo.push_back(in.u32());
        }
      });
  r.result.timing.stages_read = seconds_since(t0);
}

// Phase 2, obtain models: the models of the methods still to test, on every rank. Rank 0
// loads the finished ones; the i-th model still to train goes to the rank the executor
// gives it: rank 0 trains and saves its own as one process does, the others train theirs
// without touching a file and send each as its model-file bytes; rank 0 saves those, and
// every rank gets every model it did not train (rebuilt from its bytes).
void obtain_models(RunState& r) {
  const auto t0 = std::chrono::steady_clock::now();
  const RunOptions& options = r.options;
  r.jobs = model_jobs(r.units, r.pending, r.s.layouts.size());
  const std::vector<ModelJob>& jobs = r.jobs;
  std::vector<std::unique_ptr<TrainedMethod>>& models = r.models;
  models.resize(jobs.size());
  const auto hash_of = [&](std::size_t j) {
    return model_hash(r.units[jobs[j].units[0]].scenario, job_source(r.units, jobs[j]).layouts, jobs[j].method);
  };
  const auto rebuild = [&](std::size_t j, std::unique_ptr<TrainedMethod> t, std::string_view bytes) {
    t->model = deserialize_model(bytes, job_source(r.units, jobs[j]).name() + "/" + jobs[j].method, hash_of(j));
    models[j] = std::move(t);
  };

  std::vector<std::size_t> todo;  // indices into jobs: the models still to train
  r.executor.on_root(
      [&] {
        parallel_for(jobs.size(), options.threads, [&](std::size_t j) {
          const LayoutUnit& u = r.units[jobs[j].units[0]];
          if (auto found = find_model(u.scenario, job_source(r.units, jobs[j]), method_spec(jobs[j].method), options))
            models[j] = std::make_unique<TrainedMethod>(std::move(*found));
        });
        for (std::size_t j = 0; j < jobs.size(); ++j) {
          if (!models[j]) todo.push_back(j);
        }
      },
      [&] {
        ByteWriter w;
        for (const std::size_t j : todo) w.u32(static_cast<std::uint32_t>(j));
        return w.data();
      },
      [&](std::string_view bytes) {
        ByteReader in(bytes);
        while (in.remaining() > 0) todo.push_back(in.u32());
      });

  RunOptions here = options;  // rank 0 keeps files; elsewhere a model is trained only
  if (!r.executor.root()) {
    here.out_dir.clear();
    here.models_dir.clear();
  }
  std::vector<std::string> arrived(jobs.size());  // on rank 0: the bytes of the models trained elsewhere
  r.executor.split(
      todo.size(), 0,
      [&](const std::vector<std::size_t>& mine) {
        std::vector<std::size_t> which;
        which.reserve(mine.size());
        for (const std::size_t i : mine) which.push_back(todo[i]);
        train_models(r.units, jobs, which, models, here);
      },
      [&](std::size_t i) {
        const std::size_t j = todo[i];
        ByteWriter w;
        encode_model(w, *models[j], serialize_model(models[j]->model, hash_of(j)));
        return w.data();
      },
      [&](std::size_t i, std::string_view bytes) {
        const std::size_t j = todo[i];
        ByteReader in(bytes);
        auto t = std::make_unique<TrainedMethod>();
        arrived[j] = std::string(decode_model(in, *t));
        rebuild(j, std::move(t), arrived[j]);
      });

  r.executor.on_root(
      [&] {
        for (std::size_t j = 0; j < jobs.size() && !options.out_dir.empty(); ++j) {
          if (arrived[j].empty()) continue;
          const LayoutUnit& u = r.units[jobs[j].units[0]];
          fs::create_directories(options.out_dir + "/models");
          write_file_atomic(model_path(options.out_dir + "/models", job_source(r.units, jobs[j]).name(), jobs[j].method,
                                       u.scenario.seed),
                            arrived[j]);
        }
      },
      [&] {
        ByteWriter w;
        for (std::size_t j = 0; j < jobs.size(); ++j) {
          encode_model(w, *models[j], arrived[j].empty() ? serialize_model(models[j]->model, hash_of(j)) : arrived[j]);
        }
        return w.data();
      },
      [&](std::string_view bytes) {
        ByteReader in(bytes);
        for (std::size_t j = 0; j < jobs.size(); ++j) {
          auto t = std::make_unique<TrainedMethod>();
          const std::string_view b = decode_model(in, *t);
          if (!models[j]) rebuild(j, std::move(t), b);  // not trained on this rank
        }
      });
  r.result.timing.models = seconds_since(t0);

  r.uses.assign(jobs.size(), 0);
  for (const std::size_t i : r.pending) {
    for (const std::size_t j : r.units[i].model) {
      if (j != kNoModel) ++r.uses[j];
    }
  }
  RunTiming& timing = r.result.timing;
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    const TrainedMethod& t = *models[j];
    if (t.seconds.reused) {
      ++timing.models_loaded;
      continue;
    }
    ++timing.models_trained;
    // The layout it trained on (a cross-layout model's time goes to its first layout).
    RunTiming::Layout& lt = timing.layouts[r.unit_layout[jobs[j].units[0]]];
    lt.explore += t.seconds.explore;
    lt.cluster += t.seconds.cluster;
    lt.train += t.seconds.train;
  }
}

// Phase 3, test a unit: the test episodes of pending unit i, split over the ranks: its
// test environment k is the run's (first + k)-th episode, played with every method still
// to test by the rank the executor gives it, on that rank's threads. An episode played
// elsewhere reaches rank 0 as its stage lines (experiment/stages.h) and wall seconds.
// Returns the unit's runs (in todo order; complete on rank 0).
std::vector<MethodRun> test_unit_episodes(RunState& r, std::size_t i, std::size_t first) {
  const auto t0 = std::chrono::steady_clock::now();
  const LayoutUnit& u = r.units[i];
  const std::size_t n = static_cast<std::size_t>(u.scenario.domain_shift.test_environments);
  std::vector<MethodRun> runs = unit_runs(u);
  r.executor.split(
      n, first, [&](const std::vector<std::size_t>& mine) { test_unit(u, r.models, mine, r.options, runs); },
      [&](std::size_t k) {
        ByteWriter w;
        for (const MethodRun& run : runs) {
          const std::string line = episode_line(run.method, k, run.episodes[k]);
          w.u64(line.size());
          w.bytes(line);
          w.f64(run.episodes[k].seconds);
        }
        return w.data();
      },
      [&](std::size_t k, std::string_view bytes) {
        ByteReader in(bytes);
        for (MethodRun& run : runs) {
          EpisodeOutcome& o = run.episodes[k];
          const std::string why = read_episode_line(in.bytes(in.u64()), run.method, k, u.scenario.episode.steps, -1, o);
          if (!why.empty()) throw Error("test episode " + std::to_string(k) + " of " + run.method + ": " + why);
          o.seconds = in.f64();
        }
      });
  const double test_seconds = seconds_since(t0);
  RunTiming::Layout& lt = r.result.timing.layouts[r.unit_layout[i]];
  lt.test += test_seconds;
  lt.stages_run += static_cast<int>(runs.size());
  for (std::size_t j = 0; j < runs.size(); ++j) {
    const std::size_t m = u.todo[j];
    runs[j].seconds.test_layout = test_seconds;
    for (const EpisodeOutcome& o : runs[j].episodes) runs[j].seconds.test += o.seconds;
    if (u.model[m] != kNoModel) {
      const TrainedMethod& t = *r.models[u.model[m]];
      runs[j].seconds.explore = t.seconds.explore;
      runs[j].seconds.cluster = t.seconds.cluster;
      runs[j].seconds.train = t.seconds.train;
      runs[j].seconds.reused = t.seconds.reused;
      runs[j].model_items = t.items;
      runs[j].model_bytes = t.bytes;
      runs[j].train_steps = t.train_steps;
    }
  }
  return runs;
}

// Phase 4, write stages: rank 0 writes the stage of every method just tested on unit i,
// so an interrupted run keeps every finished unit. Then the unit's runs are finished,
// each model is freed after its last unit, and the unit's environments too.
void write_stages(RunState& r, std::size_t i, std::vector<MethodRun>& runs) {
  LayoutUnit& u = r.units[i];
  r.executor.on_root([&] {
    if (r.options.out_dir.empty()) return;
    fs::create_directories(r.options.out_dir + "/stages");
    for (const MethodRun& run : runs) {
      write_file_atomic(stage_path(r.options, *u.layout, u.scenario.seed, run.method),
                        encode_stage(stage_hash(u.scenario, *u.layout, run.method), run));
    }
    hold_after_stage_for_tests();
  });
  for (std::size_t j = 0; j < runs.size(); ++j) r.finished[i][u.todo[j]] = std::move(runs[j]);
  for (const std::size_t j : u.model) {
    if (j != kNoModel && --r.uses[j] == 0) r.models[j].reset();  // free the memory after its last unit
  }
  u.envs.reset();
}

// Phase 5, aggregate: on rank 0, which alone has every episode, the runs in order, their
// curves and comparisons (the others return the replicate seeds alone).
void aggregate_runs(RunState& r, std::chrono::steady_clock::time_point t_start) {
  r.executor.on_root([&] {
    for (std::vector<std::optional<MethodRun>>& unit : r.finished) {
      for (std::optional<MethodRun>& run : unit) r.result.runs.push_back(std::move(*run));
    }
    const auto t0 = std::chrono::steady_clock::now();
    aggregate(r.s, r.result, r.options.threads);
    r.result.timing.aggregate = seconds_since(t0);
    r.result.total_seconds = seconds_since(t_start);
  });
}

}  // namespace

ExperimentResult run_experiment(const Scenario& s, const RunOptions& options) {
  const auto t_start = std::chrono::steady_clock::now();
  s.output.validate();  // the rest is checked where it is consumed (layouts, localization, agent Defs)
  LocalExecutor local;
  ExperimentResult result;
  for (const LayoutDef& layout : s.layouts) result.timing.layouts.push_back({layout.name});
  RunState r(s, options, options.executor ? *options.executor : local, result);
  make_units(r);
  find_finished_stages(r);
  obtain_models(r);
  // Episode k of the p-th pending unit is the (n_0 + ... + n_{p-1} + k)-th of the run.
  std::size_t first_episode = 0;
  for (const std::size_t i : r.pending) {
    std::vector<MethodRun> runs = test_unit_episodes(r, i, first_episode);
    first_episode += static_cast<std::size_t>(r.units[i].scenario.domain_shift.test_environments);
    write_stages(r, i, runs);
  }
  aggregate_runs(r, t_start);
  return result;
}

EpisodeRecord record_test_episode(const Scenario& s, const LayoutDef& layout, const std::string& method, int k,
                                  const RunOptions& options) {
  const EnvironmentSet envs = make_environment_set(s, layout);
  const std::uint64_t seed = layout_seed(s, layout);
  const MethodSpec& spec = method_spec(method);
  std::unique_ptr<TrainedMethod> trained;
  if (spec.learned) {
    ModelSource source;
    std::vector<std::unique_ptr<EnvironmentSet>> others;  // a transfer's source layouts' environments
    for (const LayoutDef* l : training_layouts(s, layout, method)) {
      source.layouts.push_back(l);
      if (l == &layout) {
        source.envs.push_back(&envs);
      } else {
        others.push_back(std::make_unique<EnvironmentSet>(make_environment_set(s, *l)));
        source.envs.push_back(others.back().get());
      }
    }
    trained = std::make_unique<TrainedMethod>(obtain_model(s, source, spec, options));
  }
  const std::unique_ptr<Planner> planner = test_planner(s, spec, trained.get());
  EpisodeRecord record;
  record.layout = layout.name;
  record.method = method;
  record.test_index = k;
  const Environment env = envs.test(k);
  record.history.poles = env.map.positions();
  const auto maps = candidate_localizers(s, envs, seed, k);
  EpisodeOutcome outcome;
  ExplainingPlanner explained(*planner);  // what it weighed, for the trace's columns
  record.steps =
      play_test_episode(s, layout, env, maps, explained, method, seed, static_cast<std::size_t>(k), outcome, &record)
          .steps;
  record.scores = std::move(explained.scores);
  record.scores.resize(record.steps.size());
  record.actions = ActionSet(s.actions).size();
  return record;
}

TrainedModelInfo train_and_save(const Scenario& s, const LayoutDef& layout, const std::string& method,
                                const std::string& path, const RunOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const EnvironmentSet envs = make_environment_set(s, layout);
  RunOptions fresh = options;
  fresh.out_dir.clear();
  fresh.models_dir.clear();
  const TrainedMethod trained = obtain_model(s, ModelSource(layout, envs), method_spec(method), fresh);
  save_model(path, trained.model, model_hash(s, layout, method));
  return {trained.model.planner->memory().items(), trained.model.planner->memory().bytes(), trained.train_steps,
          seconds_since(t0)};
}

}  // namespace amm
