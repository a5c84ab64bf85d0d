// The C++ half of amm.Env (EnvCore), which steps an episode/episode_runner.h Episode and
// hands observations to NumPy, and the built-in planners as policies (PolicyCore)
// (docs/PYTHON.md). Each observation array is allocated by NumPy and written once from
// the simulator's buffers; no array aliases a buffer the next step overwrites, so
// observations kept across steps stay valid.
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "config/method.h"
#include "core/rng.h"
#include "episode/episode_runner.h"
#include "episode/reference_planners.h"
#include "experiment/experiment.h"
#include "learning/ground_feature.h"
#include "learning/model.h"
#include "python/arguments.h"
#include "python/bindings.h"
#include "render/canvas.h"
#include "render/episode_figure.h"
#include "sim/layout.h"
#include "vpr/rrf.h"

namespace amm::python {

namespace {

// The observation's layout (docs/PYTHON.md, "Observations").
enum class LandmarksMode { None, Padded, Sequence };

// NumPy scalar types of the info dict (fixed dtypes: vector envs stack them).
struct NumpyScalars {
  py::object int64, uint64;
  static const NumpyScalars& get() {
    static const NumpyScalars* n = [] {
      auto* t = new NumpyScalars;
      py::module_ np = py::module_::import("numpy");
      t->int64 = np.attr("int64");
      t->uint64 = np.attr("uint64");
      return t;
    }();
    return *n;
  }
};

class EnvCore {
 public:
  EnvCore(const py::object& scenario, const py::object& layout, const py::object& split, const py::object& method,
          bool record, const py::object& overrides, bool strict_actions, const std::string& landmarks,
          int max_landmarks, bool flat, bool ground)
      : scenario_(load_scenario(scenario_path(scenario), overrides_arg(overrides))),
        layout_(layout_of(scenario_, layout)),
        envs_(make_environment_set(scenario_, layout_)),
        method_(str_arg(method, "method")),
        record_(record),
        strict_actions_(strict_actions),
        max_landmarks_(max_landmarks),
        flat_(flat),
        ground_(ground) {
    if (const MethodSpec* spec = find_method_spec(method_)) {
      spec_ = *spec;
    } else {
      std::string names;
      for (const std::string& name : method_names()) names += (names.empty() ? "" : ", ") + name;
      throw BadInput("method: unknown method '" + method_ + "' (known: " + names + ")");
    }
    const std::string split_name = str_arg(split, "split");
    if (split_name == "train") {
      train_ = true;
      count_ = scenario_.domain_shift.train_environments;
    } else if (split_name == "test") {
      count_ = scenario_.domain_shift.test_environments;
    } else {
      throw BadInput("split: expected \"train\" or \"test\", got '" + split_name + "'");
    }
    if (landmarks == "none") {
      landmarks_ = LandmarksMode::None;
    } else if (landmarks == "padded") {
      landmarks_ = LandmarksMode::Padded;
    } else if (landmarks == "sequence") {
      landmarks_ = LandmarksMode::Sequence;
    } else {
      throw BadInput("landmarks: expected \"none\", \"padded\" or \"sequence\", got '" + landmarks + "'");
    }
    if (landmarks_ == LandmarksMode::Padded && (max_landmarks < 1 || max_landmarks > 100000)) {
      throw BadInput("max_landmarks: expected an integer in [1, 100000], got " + std::to_string(max_landmarks));
    }
    if (flat_ && landmarks_ == LandmarksMode::Sequence) {
      throw BadInput("landmarks=\"sequence\" has no fixed size: obs_mode=\"flat\" takes \"none\" or \"padded\"");
    }
    setup_ = method_setup(scenario_, layout_, method_);
    const ActionSet actions(setup_.actions);
    translations_ = matrix(static_cast<std::size_t>(actions.size()), 2);
    double* p = translations_.mutable_data();
    for (const Action& a : actions.all()) {
      *p++ = a.translation.x;
      *p++ = a.translation.y;
    }
    n_actions_ = actions.size();
  }

  void attach_model(const py::object& path_obj) {
    const std::string path = path_arg(path_obj, "attach_model: path");
    if (!spec_.learned) throw BadInput("attach_model: method '" + method_ + "' has no model (it is not learned)");
    NnqlModel model = load_model(path, model_hash(scenario_, layout_, method_));
    if (!model.recognizer) {
      throw BadInput("attach_model: model file " + path + " has no place classes (method '" + model.method +
                     "' uses the raw code as its state), so there is no RRF");
    }
    model_ = std::make_unique<NnqlModel>(std::move(model));
  }

  // A trained planner of this environment's scenario, layout and method from a model
  // file (amm.policies.nnql): the model and its greedy test copy, as `amm run` tests it.
  std::pair<std::unique_ptr<NnqlModel>, std::unique_ptr<Planner>> load_planner(const std::string& path) const {
    if (!spec_.learned) {
      throw BadInput(
          "nnql: the environment's method '" + method_ +
          "' is not learned: make the environment with the model's method (e.g. method=\"lmd_rrt_axis_origin\")");
    }
    const ModelExpectation expect = model_expectation(scenario_, method_);
    auto model = std::make_unique<NnqlModel>(load_model(path, model_hash(scenario_, layout_, method_), &expect));
    std::unique_ptr<Planner> planner = model->planner->test_copy(scenario_.nnql.unseen);
    return {std::move(model), std::move(planner)};
  }

  int num_classes() const { return model_ ? model_->recognizer->num_classes() : 0; }

  // A new episode: `seed` (re)starts the stream of episode seeds and environment draws,
  // none continues it; `env` overrides the drawn environment. `episode` K instead plays
  // `amm run`'s episode K of the split, from its streams (the master stream is not
  // touched): in the test split test episode K as run_experiment() tests this method
  // (environment K, start stream (layout seed, "test-start", K), noise (layout seed,
  // "test/<method>", K)); in the train split the K-th Q-learning episode of this
  // method's training (environment K mod N, streams (layout seed ^ hash of the method,
  // "train-start" / "train", K), learning/training.h).
  py::tuple reset(std::optional<std::uint64_t> seed, std::optional<long> env, std::optional<long long> episode = {}) {
    if (seed) {
      master_ = Rng::stream(*seed, "python/reset", 0);
      seeded_ = true;
    }
    if (env && episode) throw BadInput("reset: options[\"env\"] and options[\"episode\"] exclude each other");
    if (env && (*env < 0 || *env >= count_)) {
      throw BadInput("reset: options[\"env\"] = " + std::to_string(*env) + " is out of range: the " +
                     (train_ ? "train" : "test") + " split has environments 0.." + std::to_string(count_ - 1));
    }
    std::uint64_t episode_seed = 0;
    if (episode) {
      if (*episode < 0 || (!train_ && *episode >= count_)) {
        throw BadInput("reset: options[\"episode\"] = " + std::to_string(*episode) + " is out of range: " +
                       (train_ ? "a training episode is an integer >= 0"
                               : "the test split has episodes 0.." + std::to_string(count_ - 1)));
      }
      env_index_ = static_cast<int>(*episode % count_);
    } else {
      if (!seeded_) throw BadInput("reset: the first reset needs a seed");
      episode_seed = master_.next_u64();
      const int drawn = static_cast<int>(master_.below(static_cast<std::uint64_t>(count_)));
      env_index_ = env ? static_cast<int>(*env) : drawn;
    }
    episode_.reset();
    environment_ = train_ ? envs_.train(env_index_) : envs_.test(env_index_);
    if (episode) {
      const auto k = static_cast<std::uint64_t>(*episode);
      const std::uint64_t layout = layout_seed(scenario_, layout_);
      if (train_) {
        const std::uint64_t s = layout ^ hash_name(method_);  // experiment/models.cpp, obtain_model()
        start_rng_ = Rng::stream(s, "train-start", k);
        rng_ = Rng::stream(s, "train", k);
      } else {
        start_rng_ = Rng::stream(layout, "test-start", k);  // experiment.cpp, play_test_episode()
        rng_ = Rng::stream(layout, "test/" + method_, k);
      }
    } else {
      rng_ = Rng::stream(episode_seed, "python/episode", 0);
      start_rng_ = Rng::stream(episode_seed, "python/start", 0);
    }
    episode_ = std::make_unique<Episode>(environment_.map, setup_, rng_);
    episode_->reset(start_rng_);
    ++episodes_;
    executable_ = true;
    rays_.clear();
    detected_.clear();
    record_step();
    return py::make_tuple(observation(), info());
  }

  // The action of step() as an index in [0, n): an int or NumPy integer, never a bool, a
  // float (7.7, NaN, 7.0) or a sized array (np.array([7])): ValueError naming it.
  int action_index(const py::handle& action) const {
    if (!is_integer(action)) {
      throw BadInput("step: action must be an integer in [0, " + std::to_string(n_actions_) + "), got " + show(action));
    }
    const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(action.ptr()));
    if (!index) throw py::error_already_set();
    int overflow = 0;
    const long long a = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
    if (overflow != 0 || a < 0 || a >= n_actions_) {
      throw BadInput("step: action " + show(index) + " is out of range [0, " + std::to_string(n_actions_) + ")");
    }
    return static_cast<int>(a);
  }

  py::tuple step(const py::handle& action) {
    Episode& e = running();
    if (e.t() >= setup_.episode.steps) {
      throw std::runtime_error("step: the episode is over (truncated after " + std::to_string(setup_.episode.steps) +
                               " steps); call reset()");
    }
    const int a = action_index(action);
    const PlanContext& ctx = e.context();
    int chosen = a;
    executable_ = ctx.executable_count > 0 && (*ctx.executable)[static_cast<std::size_t>(a)] != 0;
    if (!executable_) {
      if (strict_actions_ && ctx.executable_count > 0) {
        throw BadInput("step: action " + std::to_string(a) + " is not executable at step " + std::to_string(ctx.step) +
                       " (see info[\"action_mask\"])");
      }
      chosen = -1;  // the robot stays and observes again; the step counts
    }
    const EpisodeStep& s = chosen >= 0 ? e.step(chosen) : e.stay();
    record_step();
    const bool truncated = e.t() >= setup_.episode.steps;
    return py::make_tuple(observation(), static_cast<double>(s.reward), false, truncated, info());
  }

  // The executable actions of the next step as bool [n] (sb3-contrib's action_masks()).
  py::array_t<bool> action_masks() {
    Episode& e = running();
    const PlanContext& ctx = e.context();
    auto mask = vector_array<bool>(static_cast<std::size_t>(n_actions_));
    bool* m = mask.mutable_data();
    for (int a = 0; a < n_actions_; ++a) m[a] = (*ctx.executable)[static_cast<std::size_t>(a)] != 0;
    return mask;
  }

  // A policy's choice at the current step (amm.policies): planner.choose() on this
  // episode's context with the policy's own generator; 0 when nothing is executable
  // (any action is then the no-op step). `seen` is the episode the planner last began.
  int choose(Planner& planner, Rng& rng, long long& seen) {
    Episode& e = running();
    if (e.t() >= setup_.episode.steps) throw std::runtime_error("policy: the episode is over; call reset()");
    if (seen != episodes_) {
      planner.begin_episode();
      seen = episodes_;
    }
    const PlanContext& ctx = e.context();
    if (ctx.executable_count == 0) return 0;
    return planner.choose(ctx, rng);
  }

  // Replays `actions` (as step() takes them) from reset(seed, env) on the C++ Episode
  // alone and returns the seconds spent in context() + step(): the cost step() adds to
  // is the rest (docs/PYTHON.md, "Speed").
  double native_seconds(std::uint64_t seed, long env, const std::vector<int>& actions) {
    reset(seed, env);
    Episode& e = running();
    py::gil_scoped_release release;
    const auto t0 = std::chrono::steady_clock::now();
    for (int a : actions) {
      if (e.t() >= setup_.episode.steps) break;
      const PlanContext& ctx = e.context();
      e.step(ctx.executable_count == 0 ? -1 : a);
      (void)e.context();  // step() reports the next step's mask too
    }
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  // The (obs, info) of the current step again, as reset() or step() built them: what
  // step() adds to the C++ step, measurable alone (examples/python/bench_step.py).
  py::tuple observe() {
    running();
    return py::make_tuple(observation(), info());
  }

  py::array_t<std::uint8_t> render(int size, bool rays) {
    Episode& e = running();
    if (!record_) throw std::runtime_error("render: the environment was made without render_mode=\"rgb_array\"");
    if (size < 64 || size > 8192)
      throw BadInput("render: size must be in [64, 8192] pixels, got " + std::to_string(size));
    if (!canvas_) canvas_ = make_canvas();
    EpisodeHistory in;
    in.poles = environment_.map.positions();
    for (const EpisodeStep& s : e.trace().steps) in.poses.push_back(s.pose);
    in.detected = detected_;
    in.rays = rays_;
    EpisodeFigureDef def;
    def.frame_size = size;
    def.show_rays = rays;
    const Image img = render_episode_frame(*canvas_, in, e.t(), def);
    py::array_t<std::uint8_t> out(
        {static_cast<py::ssize_t>(img.height), static_cast<py::ssize_t>(img.width), static_cast<py::ssize_t>(3)});
    std::uint8_t* dst = out.mutable_data();
    const std::uint8_t* src = img.bgr.data();
    for (std::size_t i = 0, n = static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height); i < n;
         ++i) {
      dst[3 * i] = src[3 * i + 2];
      dst[3 * i + 1] = src[3 * i + 1];
      dst[3 * i + 2] = src[3 * i];
    }
    return out;
  }

  int n_actions() const { return n_actions_; }
  int rays() const { return setup_.robot.orf.rays; }
  double max_range() const { return setup_.robot.orf.max_range; }
  int steps() const { return setup_.episode.steps; }
  int env_count() const { return count_; }
  int env_index() const { return env_index_; }
  int t() const { return episode_ ? episode_->t() : -1; }
  long long episodes() const { return episodes_; }
  std::string method() const { return method_; }
  std::string layout() const { return layout_.name; }
  std::string ics() const { return ics_mode_name(spec_.ics); }
  std::string state() const { return spec_.state == StateKind::Rrf ? "rrf" : "code"; }
  std::string landmarks_mode() const {
    return landmarks_ == LandmarksMode::None ? "none" : landmarks_ == LandmarksMode::Padded ? "padded" : "sequence";
  }
  int max_landmarks() const { return max_landmarks_; }
  bool flat() const { return flat_; }
  bool ground() const { return ground_; }
  bool strict_actions() const { return strict_actions_; }
  // The length of the flat observation: ranges, lmd_bits, rrf, ground, padded landmarks and
  // count.
  int flat_size() const {
    int n = rays() + 64 + num_classes() + (ground_ ? 4 : 0);
    if (landmarks_ == LandmarksMode::Padded) n += 2 * max_landmarks_ + 1;
    return n;
  }
  py::array_t<double> translations() const { return translations_; }
  py::array_t<double> env_poles() const {
    running_const();
    return poles_array(environment_.map);
  }
  std::string scenario_yaml() const { return to_yaml(scenario_); }

 private:
  Episode& running() {
    if (!episode_) throw std::runtime_error("the environment has not been reset: call reset() first");
    return *episode_;
  }
  void running_const() const {
    if (!episode_) throw std::runtime_error("the environment has not been reset: call reset() first");
  }

  void record_step() {
    if (!record_) return;
    const Scan& scan = episode_->scan();
    std::vector<int> hit;
    std::vector<Vec2> ends(static_cast<std::size_t>(scan.rays()));
    for (int k = 0; k < scan.rays(); ++k) {
      if (scan.hit(k)) hit.push_back(scan.pole[static_cast<std::size_t>(k)]);
      ends[static_cast<std::size_t>(k)] = scan.end_point(k);
    }
    std::sort(hit.begin(), hit.end());
    hit.erase(std::unique(hit.begin(), hit.end()), hit.end());
    detected_.push_back(std::move(hit));
    rays_.push_back(std::move(ends));
  }

  // RRF values of the current code under the attached model, K floats at `f`.
  void write_rrf(float* f, std::uint64_t code) const {
    const KMeansPlaceRecognizer& rec = *model_->recognizer;
    std::fill(f, f + rec.num_classes(), 0.0f);
    for (const RrfEntry& entry : make_rrf(rec, code, model_->planner->rrf_def()).entries) {
      f[entry.cls] = static_cast<float>(entry.value());
    }
  }

  // The `ground` observation, 4 floats at `f`: learning/ground_feature.h's distances
  // (ahead, behind, axis_ahead, axis_behind), none found within kGroundSearch read as
  // kGroundSearch (a finite bound: an observation holds no infinity).
  static void write_ground(float* f, const Perception& perception) {
    const GroundDistances d = ground_distances(perception);
    for (const double v : {d.ahead, d.behind, d.axis_ahead, d.axis_behind})
      *f++ = static_cast<float>(std::min(v, kGroundSearch));
  }

  py::object observation() const {
    const Episode& e = *episode_;
    const Scan& scan = e.scan();
    const Perception& perception = e.perception();
    const std::uint64_t code = perception.code();
    const std::vector<Landmark>& lms = perception.local_map().landmarks();
    const std::size_t kept = std::min(lms.size(), static_cast<std::size_t>(max_landmarks_));
    if (flat_) {
      // One float32 vector: the dict's fixed-size parts in the order of docs/PYTHON.md.
      auto out = vector_array<float>(static_cast<std::size_t>(flat_size()));
      float* f = out.mutable_data();
      std::memcpy(f, scan.range.data(), scan.range.size() * sizeof(float));
      f += scan.range.size();
      for (int k = 0; k < 64; ++k) *f++ = static_cast<float>((code >> k) & 1u);
      if (model_) {
        write_rrf(f, code);
        f += model_->recognizer->num_classes();
      }
      if (ground_) {
        write_ground(f, perception);
        f += 4;
      }
      if (landmarks_ == LandmarksMode::Padded) {
        std::fill(f, f + 2 * max_landmarks_, 0.0f);
        for (std::size_t i = 0; i < kept; ++i) {
          f[2 * i] = static_cast<float>(lms[i].pos.x);
          f[2 * i + 1] = static_cast<float>(lms[i].pos.y);
        }
        f += 2 * max_landmarks_;
        *f++ = static_cast<float>(kept);
      }
      return out;
    }
    py::dict obs;
    auto ranges = vector_array<float>(scan.range.size());
    std::memcpy(ranges.mutable_data(), scan.range.data(), scan.range.size() * sizeof(float));
    obs["ranges"] = std::move(ranges);
    auto bits = vector_array<std::int8_t>(64);
    std::int8_t* b = bits.mutable_data();
    for (int k = 0; k < 64; ++k) b[k] = static_cast<std::int8_t>((code >> k) & 1u);
    obs["lmd_bits"] = std::move(bits);
    if (model_) {
      auto rrf = vector_array<float>(static_cast<std::size_t>(model_->recognizer->num_classes()));
      write_rrf(rrf.mutable_data(), code);
      obs["rrf"] = std::move(rrf);
    }
    if (ground_) {
      auto ground = vector_array<float>(4);
      write_ground(ground.mutable_data(), perception);
      obs["ground"] = std::move(ground);
    }
    if (landmarks_ == LandmarksMode::Sequence) {
      auto landmarks = matrix(lms.size(), 2);
      double* p = landmarks.mutable_data();
      for (const Landmark& lm : lms) {
        *p++ = lm.pos.x;
        *p++ = lm.pos.y;
      }
      obs["landmarks"] = std::move(landmarks);
    } else if (landmarks_ == LandmarksMode::Padded) {
      auto landmarks = matrix(static_cast<std::size_t>(max_landmarks_), 2);
      double* p = landmarks.mutable_data();
      std::fill(p, p + 2 * max_landmarks_, 0.0);
      for (std::size_t i = 0; i < kept; ++i) {
        p[2 * i] = lms[i].pos.x;
        p[2 * i + 1] = lms[i].pos.y;
      }
      obs["landmarks"] = std::move(landmarks);
      auto count = vector_array<std::int64_t>(1);
      count.mutable_data()[0] = static_cast<std::int64_t>(kept);
      obs["landmark_count"] = std::move(count);
    }
    return obs;
  }

  py::dict info() {
    Episode& e = *episode_;
    const PlanContext& ctx = e.context();  // the next decision (no randomness)
    const NumpyScalars& np = NumpyScalars::get();
    py::dict info;
    auto mask = vector_array<std::int8_t>(static_cast<std::size_t>(n_actions_));
    std::int8_t* m = mask.mutable_data();
    for (int a = 0; a < n_actions_; ++a) m[a] = (*ctx.executable)[static_cast<std::size_t>(a)] != 0 ? 1 : 0;
    auto dest = matrix(static_cast<std::size_t>(n_actions_), 2);
    double* d = dest.mutable_data();
    for (const Pose2& pose : e.destinations()) {
      *d++ = pose.p.x;
      *d++ = pose.p.y;
    }
    info["action_mask"] = std::move(mask);
    info["pose"] = pose_array(e.pose());
    info["odometry"] = pose_array(e.odometry());
    info["detected"] = np.int64(e.detected_count());
    info["poles"] = np.int64(e.trace().pole_count);
    info["actions"] = std::move(dest);
    info["step"] = np.int64(e.t());
    info["env"] = np.int64(env_index_);
    info["code"] = np.uint64(py::int_(e.perception().code()));
    info["landmarks"] = np.int64(e.perception().local_map().landmarks().size());
    info["executable"] = py::bool_(executable_);
    return info;
  }

  Scenario scenario_;
  LayoutDef layout_;
  EnvironmentSet envs_;
  std::string method_;
  MethodSpec spec_;
  bool train_ = false;
  int count_ = 0;
  EpisodeSetup setup_;
  int n_actions_ = 0;
  py::array_t<double> translations_;
  std::unique_ptr<NnqlModel> model_;

  bool seeded_ = false;
  Rng master_;
  Rng rng_, start_rng_;
  int env_index_ = -1;
  long long episodes_ = 0;  // resets so far (policies begin an episode when it changes)
  bool executable_ = true;  // the last step's action was executable (info["executable"])
  Environment environment_;
  std::unique_ptr<Episode> episode_;  // refers to environment_.map and rng_

  bool record_ = false;
  bool strict_actions_ = false;
  LandmarksMode landmarks_ = LandmarksMode::None;
  int max_landmarks_ = 0;
  bool flat_ = false;
  bool ground_ = false;
  std::vector<std::vector<int>> detected_;
  std::vector<std::vector<Vec2>> rays_;
  std::unique_ptr<Canvas> canvas_;
};

// A built-in planner as a policy (amm.policies): its own generator, bound to no Env;
// choose(env) plans on that Env's current step.
class PolicyCore {
 public:
  PolicyCore(std::string name, std::unique_ptr<Planner> planner, std::uint64_t seed,
             std::unique_ptr<NnqlModel> model = nullptr)
      : name_(std::move(name)),
        model_(std::move(model)),
        planner_(std::move(planner)),
        rng_(Rng::stream(seed, "python/policy", 0)) {}
  int choose(EnvCore& env) {
    if (bound_ && bound_ != &env) throw BadInput("policy " + name_ + ": bound to another environment");
    bound_ = &env;
    return env.choose(*planner_, rng_, seen_);
  }
  std::string name() const { return name_; }

 private:
  std::string name_;
  std::unique_ptr<NnqlModel> model_;  // the planner's memory and place classes (nnql)
  std::unique_ptr<Planner> planner_;
  Rng rng_;
  const EnvCore* bound_ = nullptr;
  long long seen_ = -1;
};

std::unique_ptr<PolicyCore> make_policy(EnvCore& env, const std::string& kind, const py::object& seed_obj,
                                        const py::object& model) {
  const std::uint64_t seed = seed_arg(seed_obj, "seed");
  if (kind == "nnql") {
    auto [m, planner] = env.load_planner(path_arg(model, "nnql: model"));
    return std::make_unique<PolicyCore>(kind, std::move(planner), seed, std::move(m));
  }
  const MethodSpec* spec = find_method_spec(kind);
  if (!spec || spec->learned) throw BadInput("policy: unknown built-in policy '" + kind + "'");
  return std::make_unique<PolicyCore>(kind, make_unlearned_planner(*spec), seed);
}

}  // namespace

void bind_env(py::module_& m) {
  py::class_<EnvCore>(m, "EnvCore")
      .def(py::init<const py::object&, const py::object&, const py::object&, const py::object&, bool, const py::object&,
                    bool, const std::string&, int, bool, bool>(),
           py::arg("scenario"), py::arg("layout"), py::arg("split"), py::arg("method"), py::arg("record"),
           py::arg("overrides"), py::arg("strict_actions"), py::arg("landmarks"), py::arg("max_landmarks"),
           py::arg("flat"), py::arg("ground") = false)
      .def("attach_model", &EnvCore::attach_model, py::arg("path"))
      .def("reset", &EnvCore::reset, py::arg("seed"), py::arg("env"), py::arg("episode") = py::none())
      .def("step", &EnvCore::step, py::arg("action"))
      .def("action_masks", &EnvCore::action_masks)
      .def("render", &EnvCore::render, py::arg("size"), py::arg("rays"))
      .def("observe", &EnvCore::observe)
      .def("native_seconds", &EnvCore::native_seconds, py::arg("seed"), py::arg("env"), py::arg("actions"))
      .def_property_readonly("num_classes", &EnvCore::num_classes)
      .def_property_readonly("n_actions", &EnvCore::n_actions)
      .def_property_readonly("rays", &EnvCore::rays)
      .def_property_readonly("max_range", &EnvCore::max_range)
      .def_property_readonly("steps", &EnvCore::steps)
      .def_property_readonly("env_count", &EnvCore::env_count)
      .def_property_readonly("env_index", &EnvCore::env_index)
      .def_property_readonly("t", &EnvCore::t)
      .def_property_readonly("episodes", &EnvCore::episodes)
      .def_property_readonly("method", &EnvCore::method)
      .def_property_readonly("layout", &EnvCore::layout)
      .def_property_readonly("ics", &EnvCore::ics)
      .def_property_readonly("state", &EnvCore::state)
      .def_property_readonly("landmarks", &EnvCore::landmarks_mode)
      .def_property_readonly("max_landmarks", &EnvCore::max_landmarks)
      .def_property_readonly("flat", &EnvCore::flat)
      .def_property_readonly("ground", &EnvCore::ground)
      .def_property_readonly("flat_size", &EnvCore::flat_size)
      .def_property_readonly("strict_actions", &EnvCore::strict_actions)
      .def_property_readonly("translations", &EnvCore::translations)
      .def("poles", &EnvCore::env_poles)
      .def("scenario_yaml", &EnvCore::scenario_yaml);

  py::class_<PolicyCore>(m, "PolicyCore")
      .def(py::init(&make_policy), py::arg("env"), py::arg("kind"), py::arg("seed"), py::arg("model") = py::none())
      .def("choose", &PolicyCore::choose, py::arg("env"))
      .def_property_readonly("name", &PolicyCore::name);
}

}  // namespace amm::python
