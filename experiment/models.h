// The model cache of the runner: a learned method's model is found in the run's folders
// (a matching file is reused, a stale or damaged one said aloud and retrained) or
// trained and saved; between ranks a model travels as its bytes and its stage report.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "config/method.h"
#include "core/binary_io.h"
#include "experiment/experiment.h"
#include "learning/model.h"

namespace amm::runner_detail {

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct TrainedMethod {
  NnqlModel model;
  StageSeconds seconds;
  long train_steps = 0;
  // The memory's size as trained or loaded here (a model moved between ranks reports
  // the sizes of the one it was made from).
  std::size_t items = 0, bytes = 0;
};

// What trains one model: one layout's training environments, or several layouts' (a
// cross-layout transfer NAME@A+B), each layout with its environment set.
struct ModelSource {
  std::vector<const LayoutDef*> layouts;
  std::vector<const EnvironmentSet*> envs;  // per layout
  ModelSource(const LayoutDef& layout, const EnvironmentSet& set) : layouts{&layout}, envs{&set} {}
  ModelSource() = default;
  // The layout names joined by '+' (one layout: its name).
  std::string name() const;
};

// models/<layout>__<method>__seed<S>.ammmodel: one folder holds every replicate's. A
// cross-layout model's <layout> is its layouts' names joined by '+'.
std::string model_path(const std::string& dir, const std::string& layout, const std::string& method,
                       std::uint64_t seed);
long planned_train_steps(const Scenario& s);
// The checks of a model file `path` to be written in `dir` (RunOptions::keep_in_models_dir),
// as `amm run` checks its models/ folder: dir a writable folder (its stale temporary
// files removed), path a regular file or new. Throws IoError (an input error) otherwise.
void check_model_output(const std::string& dir, const std::string& path);
// A finished model from options' folders (models_dir first, then out_dir/models, then
// each stage source's models/, those silently when they do not match), if one matches
// the scenario.
std::optional<TrainedMethod> find_model(const Scenario& s, const ModelSource& source, const MethodSpec& spec,
                                        const RunOptions& options);
// find_model(), else train_model(). `show_progress` false: no bars (models trained side
// by side share one outer bar).
TrainedMethod obtain_model(const Scenario& s, const ModelSource& source, const MethodSpec& spec,
                           const RunOptions& options, bool show_progress = true);
// Trains the model without looking for a finished one, and saves it in options' folders
// (out_dir/models; models_dir with keep_in_models_dir, checked before training). One
// layout: exploration, place classes and Q-learning on its environments (streams from
// layout_seed ^ hash_name(method)). Several (docs/SCENARIOS.md, "Transfers"): each
// layout explored as a model of it alone explores it, the place classes built from all
// their codes (stream "place-classes/A+B" of the first layout's seed), Q-learning over
// every layout's environments in turn (learning/training.h, train_q), so the model sees
// each layout's training episodes: L times the training steps of one layout.
TrainedMethod train_model(const Scenario& s, const ModelSource& source, const MethodSpec& spec,
                          const RunOptions& options, bool show_progress = true);
// A model as it travels between ranks: what the stage reports of it, then its bytes.
void encode_model(ByteWriter& w, const TrainedMethod& t, const std::string& bytes);
// Reads one model written by encode_model(); returns its bytes, fills the rest of `t`.
std::string_view decode_model(ByteReader& r, TrainedMethod& t);

}  // namespace amm::runner_detail
