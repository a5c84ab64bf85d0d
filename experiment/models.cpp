#include "experiment/models.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>

#include "config/method.h"
#include "core/atomic_file.h"
#include "core/binary_io.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "core/statistics.h"
#include "core/text.h"
#include "episode/episode_record.h"
#include "experiment/stages.h"
#include "experiment/step_localizer.h"
#include "experiment/training_reward.h"
#include "learning/model.h"
#include "learning/training.h"
#include "matching/ransac_localizer.h"

namespace amm {

// What identifies a model: the layouts it trains on and the hash of what it depends on
// (declared in experiment/experiment.h).

using runner_detail::reduced;
using runner_detail::yaml_without;

std::vector<const LayoutDef*> training_layouts(const Scenario& s, const LayoutDef& layout, const std::string& method) {
  const MethodName name = split_method(method);
  if (name.sources.empty()) return {&layout};
  std::vector<const LayoutDef*> out;
  for (const std::string& source : name.sources) {
    const auto found =
        std::find_if(s.layouts.begin(), s.layouts.end(), [&](const LayoutDef& l) { return l.name == source; });
    if (found == s.layouts.end()) throw Error("method '" + method + "' names a layout the scenario does not have");
    out.push_back(&*found);
  }
  return out;
}

std::uint64_t model_hash(const Scenario& s, const std::vector<const LayoutDef*>& layouts, const std::string& method) {
  if (layouts.empty()) throw Error("model_hash: no layout");
  Scenario r = reduced(s, *layouts[0]);
  r.layouts.clear();
  for (const LayoutDef* l : layouts) r.layouts.push_back(*l);
  r.methods = {method};
  r.domain_shift.test_environments = DomainShiftDef{}.test_environments;  // test-only
  r.nnql.unseen = NnqlDef{}.unseen;                                       // test-only
  runner_detail::drop_unread_ics(r, method);
  // The localization, reference and output sections are test-only: left out of the
  // text, so a new key (or value) there never makes a trained model stale. A reward that
  // localizes (nnql.reward other than detected) trains with the localization section:
  // then it is part of the model.
  if (s.nnql.reward != NnqlReward::Detected) return fnv1a64(yaml_without(r, {"reference", "output"}));
  return fnv1a64(yaml_without(r, {"localization", "reference", "output"}));
}

std::uint64_t model_hash(const Scenario& s, const LayoutDef& layout, const std::string& method) {
  return model_hash(s, std::vector<const LayoutDef*>{&layout}, method);
}

}  // namespace amm

namespace amm::runner_detail {

namespace fs = std::filesystem;

std::string ModelSource::name() const {
  std::string out;
  for (const LayoutDef* l : layouts) out += (out.empty() ? "" : "+") + l->name;
  return out;
}

std::string model_path(const std::string& dir, const std::string& layout, const std::string& method,
                       std::uint64_t seed) {
  return dir + "/" + layout + "__" + method + "__seed" + std::to_string(seed) + ".ammmodel";
}

long planned_train_steps(const Scenario& s) {
  return static_cast<long>(s.domain_shift.train_environments) * s.nnql.epochs * s.episode.steps;
}

void check_model_output(const std::string& dir, const std::string& path) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw IoError("cannot keep a trained model in " + dir + ": not a folder");
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw IoError("cannot keep a trained model in " + dir + ": " + std::strerror(errno));
  remove_stale_temp_files(dir);
  if (fs::exists(fs::symlink_status(path, ec))) check_output_path(path, false);
}

namespace {

void note_sizes(TrainedMethod& t) {
  t.items = t.model.planner->memory().items();
  t.bytes = t.model.planner->memory().bytes();
}

}  // namespace

std::optional<TrainedMethod> find_model(const Scenario& s, const ModelSource& source, const MethodSpec& spec,
                                        const RunOptions& options) {
  const std::uint64_t hash = model_hash(s, source.layouts, spec.name);
  const std::string name = source.name();
  std::vector<std::string> candidates;
  if (!options.models_dir.empty()) {
    candidates.push_back(model_path(options.models_dir, name, spec.name, s.seed));
    // A model written by `amm train --out DIR/<layout>__<method>.ammmodel`.
    candidates.push_back(options.models_dir + "/" + name + "__" + spec.name + ".ammmodel");
  }
  if (!options.out_dir.empty()) candidates.push_back(model_path(options.out_dir + "/models", name, spec.name, s.seed));
  // Other runs' folders (--reuse) come last; their models of other scenarios are what
  // such folders mostly hold, so those are passed over without a word.
  const std::size_t own = candidates.size();
  for (const std::string& dir : options.stage_sources)
    candidates.push_back(model_path(dir + "/models", name, spec.name, s.seed));
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const std::string& path = candidates[c];
    if (!fs::exists(path)) continue;
    try {
      TrainedMethod out;
      out.train_steps = planned_train_steps(s) * static_cast<long>(source.layouts.size());
      ModelExpectation expect = model_expectation(s, spec.name);
      expect.max_items *= source.layouts.size();  // each layout's training steps
      out.model = load_model(path, hash, &expect);
      out.seconds.reused = true;
      note_sizes(out);
      return out;
    } catch (const InputError& e) {
      // A stale model (another scenario) is retrained; a damaged or unreadable one too,
      // said aloud (ModelError, IoError).
      if (c < own) std::fprintf(stderr, "amm: not reusing %s: %s\n", path.c_str(), e.what());
    }
  }
  return std::nullopt;
}

TrainedMethod obtain_model(const Scenario& s, const ModelSource& source, const MethodSpec& spec,
                           const RunOptions& options, bool show_progress) {
  if (std::optional<TrainedMethod> found = find_model(s, source, spec, options)) return std::move(*found);
  return train_model(s, source, spec, options, show_progress);
}

TrainedMethod train_model(const Scenario& s, const ModelSource& source, const MethodSpec& spec,
                          const RunOptions& options, bool show_progress) {
  const std::uint64_t hash = model_hash(s, source.layouts, spec.name);
  const std::string name = source.name();
  const std::string keep = options.keep_in_models_dir && !options.models_dir.empty()
                               ? model_path(options.models_dir, name, spec.name, s.seed)
                               : std::string();
  if (!keep.empty()) check_model_output(options.models_dir, keep);  // before training, not after
  TrainedMethod out;

  // Per layout: its streams' seed, episode setup and reward.
  std::vector<TrainingSource> sources;
  std::vector<std::unique_ptr<LocalizationReward>> rewards;
  for (std::size_t l = 0; l < source.layouts.size(); ++l) {
    const LayoutDef& layout = *source.layouts[l];
    TrainingSource src{source.envs[l], method_setup(s, layout, spec.name),
                       layout_seed(s, layout) ^ hash_name(spec.name), nullptr};
    if (s.nnql.reward != NnqlReward::Detected) {
      rewards.push_back(std::make_unique<LocalizationReward>(s, *source.envs[l], src.seed));
      src.reward = rewards.back().get();
    }
    sources.push_back(src);
  }
  const std::string label = name + "/" + spec.name;
  const int n = s.domain_shift.train_environments;
  auto t0 = std::chrono::steady_clock::now();
  out.model.method = spec.name;
  out.model.ics = spec.ics;
  if (spec.state == StateKind::Rrf) {
    std::vector<std::uint64_t> codes;
    {
      std::optional<ProgressBar> bar;
      if (show_progress) bar.emplace(label + " explore", static_cast<std::size_t>(n) * sources.size());
      for (const TrainingSource& src : sources) {
        const std::vector<std::uint64_t> more =
            collect_descriptors(*src.envs, src.setup, src.seed, options.threads, bar ? &*bar : nullptr);
        codes.insert(codes.end(), more.begin(), more.end());
      }
      if (bar) bar->finish();
    }
    out.seconds.explore = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    std::optional<ProgressBar> bar;
    if (show_progress) bar.emplace(label + " place classes", static_cast<std::size_t>(s.vpr.iterations));
    Rng rng = sources.size() == 1 ? Rng::stream(sources[0].seed, "place-classes", 0)
                                  : Rng::stream(sources[0].seed, "place-classes/" + name, 0);
    PlaceClasses classes = build_place_classes(codes, s.vpr, rng, options.threads, nullptr, bar ? &*bar : nullptr);
    if (bar) bar->finish();
    out.model.recognizer = std::make_unique<KMeansPlaceRecognizer>(std::move(classes));
    out.seconds.cluster = seconds_since(t0);
  }
  t0 = std::chrono::steady_clock::now();
  const ActionSet actions(sources[0].setup.actions);
  out.model.planner =
      std::make_unique<NnqlPlanner>(spec.name, s.nnql, spec.state, actions.size(), out.model.recognizer.get(), s.rrf);
  {
    std::optional<ProgressBar> bar;
    if (show_progress) {
      bar.emplace(label + " Q-learning",
                  static_cast<std::size_t>(n) * static_cast<std::size_t>(s.nnql.epochs) * sources.size());
    }
    const TrainingStats stats = train_q(*out.model.planner, sources, s.nnql.epochs, bar ? &*bar : nullptr);
    if (bar) bar->finish();
    out.train_steps = stats.steps;
  }
  out.seconds.train = seconds_since(t0);
  note_sizes(out);
  if (!options.out_dir.empty()) {
    fs::create_directories(options.out_dir + "/models");
    save_model(model_path(options.out_dir + "/models", name, spec.name, s.seed), out.model, hash);
  }
  if (!keep.empty()) save_model(keep, out.model, hash);
  return out;
}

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

}  // namespace amm::runner_detail
