// The Python extension amm._amm (docs/PYTHON.md): the library's tools as functions, and
// the C++ half of amm.Env (EnvCore), which steps an episode/episode_runner.h Episode and
// hands observations to NumPy.
//
// Every call goes to the library; nothing here re-implements it. Errors of bad input
// (scenario, layout, environment, pose, action, model, map files) are ValueError with
// the library's message. Each observation array is allocated by NumPy and written once
// from the simulator's buffers; no array aliases a buffer the next step overwrites, so
// observations kept across steps stay valid.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "episode/episode_runner.h"
#include "learning/model.h"
#include "core/atomic_file.h"
#include "experiment/experiment.h"
#include "matching/localizer.h"
#include "app/localizer_cli.h"
#include "config/method.h"
#include "config/scenario.h"
#include "render/canvas.h"
#include "render/episode_figure.h"
#include "sim/layout.h"
#include "app/cli_env.h"
#include "vpr/error.h"
#include "vpr/rrf.h"

namespace py = pybind11;
using namespace amm;

namespace {

// Input errors of the library: all become ValueError.
struct BadInput : InputError {
  using InputError::InputError;
};

// `overrides`: "key.path=value" strings, as `amm --set` takes them.
Scenario load_scenario(const std::optional<std::string>& path, const std::vector<std::string>& overrides = {}) {
  return path ? load_scenario_file(*path, overrides) : builtin_scenario(overrides);
}

// A scenario argument: None (the built-in quick scenario), a str or an os.PathLike.
std::optional<std::string> scenario_path(const py::object& scenario) {
  if (scenario.is_none()) return std::nullopt;
  return py::module_::import("os").attr("fspath")(scenario).cast<std::string>();
}

// A layout by name ("road") or by index into the scenario's layouts.
const LayoutDef& layout_of(const Scenario& s, const py::object& layout) {
  if (py::isinstance<py::str>(layout)) return pick_layout(s, layout.cast<std::string>());
  if (!py::isinstance<py::int_>(layout) || py::isinstance<py::bool_>(layout)) {
    throw BadInput("layout: expected a name or an index, got " + py::repr(layout).cast<std::string>());
  }
  const long i = layout.cast<long>();
  if (i < 0 || i >= static_cast<long>(s.layouts.size())) {
    throw BadInput("layout: index " + std::to_string(i) + " is out of range (the scenario has " +
                   std::to_string(s.layouts.size()) + " layouts)");
  }
  return s.layouts[static_cast<std::size_t>(i)];
}

template <class T>
py::array_t<T> vector_array(std::size_t n) {
  return py::array_t<T>(static_cast<py::ssize_t>(n));
}

py::array_t<double> matrix(std::size_t rows, std::size_t cols) {
  return py::array_t<double>({static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(cols)});
}

py::array_t<double> poles_array(const PoleMap& map) {
  py::array_t<double> out = matrix(map.size(), 2);
  double* p = out.mutable_data();
  for (const Pole& pole : map.poles) {
    *p++ = pole.x;
    *p++ = pole.y;
  }
  return out;
}

PoleMap pole_map_of(const py::array_t<double, py::array::c_style | py::array::forcecast>& xy, const char* what) {
  if (xy.ndim() != 2 || xy.shape(1) != 2) {
    throw BadInput(std::string(what) + ": expected an array of shape [n, 2] (x, y), got " +
                   std::to_string(xy.ndim()) + " dimension(s)");
  }
  PoleMap map;
  map.poles.resize(static_cast<std::size_t>(xy.shape(0)));
  const double* p = xy.data();
  for (Pole& pole : map.poles) {
    pole.x = static_cast<float>(*p++);
    pole.y = static_cast<float>(*p++);
  }
  return map;
}

py::array_t<double> pose_array(const Pose2& pose) {
  py::array_t<double> out = vector_array<double>(3);
  double* p = out.mutable_data();
  p[0] = pose.p.x;
  p[1] = pose.p.y;
  p[2] = rad2deg(pose.theta);
  return out;
}

// ---- functions -------------------------------------------------------------------

py::array_t<double> py_poles(const py::object& scenario, const std::string& env, const py::object& layout,
                             const std::vector<std::string>& overrides) {
  const Scenario s = load_scenario(scenario_path(scenario), overrides);
  const LayoutDef& l = layout_of(s, layout);
  const EnvRef ref = parse_env_ref(env, s.domain_shift);
  return poles_array(resolve_env(make_environment_set(s, l), ref));
}

py::dict py_scan(const py::object& scenario, const std::string& env, const std::vector<double>& pose,
                 const py::object& layout, const std::vector<std::string>& overrides) {
  if (pose.size() != 3) throw BadInput("pose: expected (x, y, theta_deg), got " + std::to_string(pose.size()) + " numbers");
  const Scenario s = load_scenario(scenario_path(scenario), overrides);
  const LayoutDef& l = layout_of(s, layout);
  const EnvRef ref = parse_env_ref(env, s.domain_shift);
  const Pose2 p{{pose[0], pose[1]}, wrap_angle(deg2rad(pose[2]))};
  const Scan scan = scan_at(s, l, resolve_env(make_environment_set(s, l), ref), p);
  const auto n = static_cast<std::size_t>(scan.rays());
  auto ray = vector_array<std::int32_t>(n), pole = vector_array<std::int32_t>(n);
  auto angle = vector_array<double>(n), range = vector_array<double>(n), hx = vector_array<double>(n),
       hy = vector_array<double>(n);
  auto valid = vector_array<std::uint8_t>(n);
  for (int k = 0; k < scan.rays(); ++k) {
    const auto i = static_cast<std::size_t>(k);
    const Vec2 e = scan.end_point(k);
    ray.mutable_data()[i] = k;
    angle.mutable_data()[i] = rad2deg(scan.angle(k));
    range.mutable_data()[i] = scan.range[i];
    hx.mutable_data()[i] = e.x;
    hy.mutable_data()[i] = e.y;
    pole.mutable_data()[i] = scan.pole[i];
    valid.mutable_data()[i] = scan.valid[i];
  }
  py::dict d;
  d["ray"] = ray;
  d["angle_deg"] = angle;
  d["range"] = range;
  d["hit_x"] = hx;
  d["hit_y"] = hy;
  d["pole"] = pole;
  d["valid"] = valid;
  return d;
}

py::array_t<double> py_localize(const py::array_t<double, py::array::c_style | py::array::forcecast>& map_xy,
                                const py::array_t<double, py::array::c_style | py::array::forcecast>& local_xy,
                                int top, std::uint64_t seed) {
  const PoleMap map = pole_map_of(map_xy, "map_xy"), local = pole_map_of(local_xy, "local_xy");
  std::vector<PoseHypothesis> hyps;
  {
    py::gil_scoped_release release;
    hyps = localize_hypotheses(map, local, top, seed);
  }
  const std::size_t k = std::min(hyps.size(), static_cast<std::size_t>(top));
  py::array_t<double> out = matrix(k, 4);
  double* p = out.mutable_data();
  for (std::size_t i = 0; i < k; ++i) {
    double deg = rad2deg(wrap_angle(hyps[i].pose.theta));
    if (deg <= -180.0) deg += 360.0;  // (-180, 180], as `amm localize` prints it
    *p++ = hyps[i].pose.p.x;
    *p++ = hyps[i].pose.p.y;
    *p++ = deg;
    *p++ = hyps[i].score;
  }
  return out;
}

// ---- the environment ---------------------------------------------------------------

class EnvCore {
 public:
  EnvCore(const py::object& scenario, const py::object& layout, const std::string& split, const std::string& method,
          bool record, const std::vector<std::string>& overrides)
      : scenario_(load_scenario(scenario_path(scenario), overrides)),
        layout_(layout_of(scenario_, layout)),
        envs_(make_environment_set(scenario_, layout_)),
        method_(method),
        record_(record) {
    if (const MethodSpec* spec = find_method_spec(method)) {
      spec_ = *spec;
    } else {
      std::string names;
      for (const std::string& name : method_names()) names += (names.empty() ? "" : ", ") + name;
      throw BadInput("method: unknown method '" + method + "' (known: " + names + ")");
    }
    if (split == "train") {
      train_ = true;
      count_ = scenario_.domain_shift.train_environments;
    } else if (split == "test") {
      count_ = scenario_.domain_shift.test_environments;
    } else {
      throw BadInput("split: expected \"train\" or \"test\", got '" + split + "'");
    }
    setup_ = method_setup(scenario_, layout_, method);
    const ActionSet actions(setup_.actions);
    translations_ = matrix(static_cast<std::size_t>(actions.size()), 2);
    double* p = translations_.mutable_data();
    for (const Action& a : actions.all()) {
      *p++ = a.translation.x;
      *p++ = a.translation.y;
    }
    n_actions_ = actions.size();
  }

  void attach_model(const std::string& path) {
    if (!spec_.learned) throw BadInput("attach_model: method '" + method_ + "' has no model (it is not learned)");
    NnqlModel model = load_model(path, model_hash(scenario_, layout_, method_));
    if (!model.recognizer) {
      throw BadInput("attach_model: model file " + path + " has no place classes (method '" + model.method +
                     "' uses the raw code as its state), so there is no RRF");
    }
    model_ = std::make_unique<NnqlModel>(std::move(model));
  }

  int num_classes() const { return model_ ? model_->recognizer->num_classes() : 0; }

  // A new episode: `seed` (re)starts the stream of episode seeds and environment draws,
  // none continues it; `env` overrides the drawn environment.
  py::tuple reset(std::optional<std::uint64_t> seed, std::optional<long> env) {
    if (seed) {
      master_ = Rng::stream(*seed, "python/reset", 0);
      seeded_ = true;
    }
    if (!seeded_) throw BadInput("reset: the first reset needs a seed");
    if (env && (*env < 0 || *env >= count_)) {
      throw BadInput("reset: options[\"env\"] = " + std::to_string(*env) + " is out of range: the " +
                     (train_ ? "train" : "test") + " split has environments 0.." + std::to_string(count_ - 1));
    }
    const std::uint64_t episode_seed = master_.next_u64();
    const int drawn = static_cast<int>(master_.below(static_cast<std::uint64_t>(count_)));
    env_index_ = env ? static_cast<int>(*env) : drawn;
    episode_.reset();
    environment_ = train_ ? envs_.train(env_index_) : envs_.test(env_index_);
    rng_ = Rng::stream(episode_seed, "python/episode", 0);
    start_rng_ = Rng::stream(episode_seed, "python/start", 0);
    episode_ = std::make_unique<Episode>(environment_.map, setup_, rng_);
    episode_->reset(start_rng_);
    rays_.clear();
    detected_.clear();
    record_step();
    return py::make_tuple(observation(), info());
  }

  py::tuple step(const py::handle& action) {
    Episode& e = running();
    if (e.t() >= setup_.episode.steps) {
      throw std::runtime_error("step: the episode is over (truncated after " + std::to_string(setup_.episode.steps) +
                               " steps); call reset()");
    }
    if (!PyIndex_Check(action.ptr()) || py::isinstance<py::bool_>(action)) {
      throw BadInput("step: action must be an integer in [0, " + std::to_string(n_actions_) + "), got " +
                     py::repr(action).cast<std::string>());
    }
    const py::int_ index(py::reinterpret_borrow<py::object>(action));
    int overflow = 0;
    const long long a = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
    if (overflow != 0 || a < 0 || a >= n_actions_) {
      throw BadInput("step: action " + py::repr(index).cast<std::string>() + " is out of range [0, " +
                     std::to_string(n_actions_) + ")");
    }
    const PlanContext& ctx = e.context();
    int chosen = static_cast<int>(a);
    if (ctx.executable_count == 0) {
      chosen = -1;  // nothing is executable: the robot stays, as in the C++ episode
    } else if (!(*ctx.executable)[static_cast<std::size_t>(a)]) {
      throw BadInput("step: action " + std::to_string(a) + " is not executable at step " + std::to_string(ctx.step) +
                     " (see info[\"action_mask\"])");
    }
    const EpisodeStep& s = e.step(chosen);
    record_step();
    const bool truncated = e.t() >= setup_.episode.steps;
    return py::make_tuple(observation(), static_cast<double>(s.reward), false, truncated, info());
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
    if (size < 64 || size > 8192) throw BadInput("render: size must be in [64, 8192] pixels, got " + std::to_string(size));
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
    py::array_t<std::uint8_t> out({static_cast<py::ssize_t>(img.height), static_cast<py::ssize_t>(img.width),
                                   static_cast<py::ssize_t>(3)});
    std::uint8_t* dst = out.mutable_data();
    const std::uint8_t* src = img.bgr.data();
    for (std::size_t i = 0, n = static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height); i < n; ++i) {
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
  std::string method() const { return method_; }
  std::string layout() const { return layout_.name; }
  std::string ics() const { return ics_mode_name(spec_.ics); }
  std::string state() const { return spec_.state == StateKind::Rrf ? "rrf" : "code"; }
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

  py::dict observation() const {
    const Episode& e = *episode_;
    const Scan& scan = e.scan();
    const Perception& perception = e.perception();
    py::dict obs;
    auto ranges = vector_array<float>(scan.range.size());
    std::memcpy(ranges.mutable_data(), scan.range.data(), scan.range.size() * sizeof(float));
    obs["ranges"] = std::move(ranges);
    auto bits = vector_array<std::uint8_t>(64);
    std::uint8_t* b = bits.mutable_data();
    const std::uint64_t code = perception.code();
    for (int k = 0; k < 64; ++k) b[k] = static_cast<std::uint8_t>((code >> k) & 1u);
    obs["lmd_bits"] = std::move(bits);
    if (model_) {
      const KMeansPlaceRecognizer& rec = *model_->recognizer;
      auto rrf = vector_array<float>(static_cast<std::size_t>(rec.num_classes()));
      float* f = rrf.mutable_data();
      std::fill(f, f + rec.num_classes(), 0.0f);
      for (const RrfEntry& entry : make_rrf(rec, code, model_->planner->rrf_def()).entries) {
        f[entry.cls] = static_cast<float>(entry.value());
      }
      obs["rrf"] = std::move(rrf);
    }
    const std::vector<Landmark>& lms = perception.local_map().landmarks();
    auto landmarks = matrix(lms.size(), 2);
    double* p = landmarks.mutable_data();
    for (const Landmark& lm : lms) {
      *p++ = lm.pos.x;
      *p++ = lm.pos.y;
    }
    obs["landmarks"] = std::move(landmarks);
    return obs;
  }

  py::dict info() {
    Episode& e = *episode_;
    const PlanContext& ctx = e.context();  // the next decision (no randomness)
    py::dict info;
    auto mask = vector_array<bool>(static_cast<std::size_t>(n_actions_));
    bool* m = mask.mutable_data();
    for (int a = 0; a < n_actions_; ++a) m[a] = (*ctx.executable)[static_cast<std::size_t>(a)] != 0;
    auto dest = matrix(static_cast<std::size_t>(n_actions_), 2);
    double* d = dest.mutable_data();
    for (const Pose2& pose : e.destinations()) {
      *d++ = pose.p.x;
      *d++ = pose.p.y;
    }
    info["action_mask"] = std::move(mask);
    info["pose"] = pose_array(e.pose());
    info["odometry"] = pose_array(e.odometry());
    info["detected"] = e.detected_count();
    info["poles"] = e.trace().pole_count;
    info["actions"] = std::move(dest);
    info["step"] = e.t();
    info["env"] = env_index_;
    info["code"] = py::int_(e.perception().code());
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
  Environment environment_;
  std::unique_ptr<Episode> episode_;  // refers to environment_.map and rng_

  bool record_ = false;
  std::vector<std::vector<int>> detected_;
  std::vector<std::vector<Vec2>> rays_;
  std::unique_ptr<Canvas> canvas_;
};

}  // namespace

PYBIND11_MODULE(_amm, m) {
  m.doc() = "amm: the C++ core of the Python module (docs/PYTHON.md)";

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const RenderError& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });

  m.attr("LOCALIZE_CLI_SEED") = py::int_(kLocalizeCliSeed);

  const std::vector<std::string> none;
  m.def("poles", &py_poles, py::arg("scenario") = py::none(), py::arg("env") = "test:3", py::arg("layout") = 0,
        py::kw_only(), py::arg("overrides") = none);
  m.def("scan", &py_scan, py::arg("scenario"), py::arg("env"), py::arg("pose"), py::arg("layout") = 0, py::kw_only(),
        py::arg("overrides") = none);
  m.def("localize", &py_localize, py::arg("map_xy"), py::arg("local_xy"), py::arg("top") = 5,
        py::arg("seed") = kLocalizeCliSeed);
  m.def("methods", [] { return method_names(); });
  m.def("layouts", [](const py::object& scenario, const std::vector<std::string>& overrides) {
    std::vector<std::string> names;
    for (const LayoutDef& l : load_scenario(scenario_path(scenario), overrides).layouts) names.push_back(l.name);
    return names;
  }, py::arg("scenario") = py::none(), py::kw_only(), py::arg("overrides") = none);

  py::class_<EnvCore>(m, "EnvCore")
      .def(py::init<const py::object&, const py::object&, const std::string&, const std::string&, bool,
                    const std::vector<std::string>&>(),
           py::arg("scenario"), py::arg("layout"), py::arg("split"), py::arg("method"), py::arg("record"),
           py::arg("overrides"))
      .def("attach_model", &EnvCore::attach_model, py::arg("path"))
      .def("reset", &EnvCore::reset, py::arg("seed"), py::arg("env"))
      .def("step", &EnvCore::step, py::arg("action"))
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
      .def_property_readonly("method", &EnvCore::method)
      .def_property_readonly("layout", &EnvCore::layout)
      .def_property_readonly("ics", &EnvCore::ics)
      .def_property_readonly("state", &EnvCore::state)
      .def_property_readonly("translations", &EnvCore::translations)
      .def("poles", &EnvCore::env_poles)
      .def("scenario_yaml", &EnvCore::scenario_yaml);
}
