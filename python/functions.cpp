// The library's tools as functions of amm._amm (docs/PYTHON.md, "Functions"): poles,
// scan, localize, methods, layouts and amm run's statistics.
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>

#include "app/cli_env.h"
#include "app/localizer_cli.h"
#include "config/method.h"
#include "core/rng.h"
#include "core/statistics.h"
#include "experiment/experiment.h"
#include "python/arguments.h"
#include "python/bindings.h"

namespace amm::python {

namespace {

py::array_t<double> py_poles(const py::object& scenario, const py::object& env, const py::object& layout,
                             const py::object& overrides) {
  const Scenario s = load_scenario(scenario_path(scenario), overrides_arg(overrides));
  const LayoutDef& l = layout_of(s, layout);
  const EnvRef ref = parse_env_ref(str_arg(env, "env"), s.domain_shift);
  return poles_array(resolve_env(make_environment_set(s, l), ref));
}

// A pose (x, y, theta_deg): three finite numbers (`amm scan --pose` reads no other).
Pose2 pose_arg(const py::handle& v) {
  const auto a = float_array(v, "pose", "(x, y, theta_deg), three numbers");
  if (a.ndim() != 1 || a.shape(0) != 3) {
    throw BadInput("pose: expected (x, y, theta_deg), three numbers, got shape " + shape_text(a));
  }
  static const char* names[3] = {"x", "y", "theta_deg"};
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(a.data()[k])) {
      throw BadInput(std::string("pose: ") + names[k] + " is not a finite number (" + number_text(a.data()[k]) + ")");
    }
  }
  return {{a.data()[0], a.data()[1]}, wrap_angle(deg2rad(a.data()[2]))};
}

py::dict py_scan(const py::object& scenario, const py::object& env, const py::object& pose, const py::object& layout,
                 const py::object& overrides) {
  const Pose2 p = pose_arg(pose);
  const Scenario s = load_scenario(scenario_path(scenario), overrides_arg(overrides));
  const LayoutDef& l = layout_of(s, layout);
  const EnvRef ref = parse_env_ref(str_arg(env, "env"), s.domain_shift);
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

py::array_t<double> py_localize(const py::object& map_xy, const py::object& local_xy, const py::object& top_arg,
                                const py::object& seed_obj) {
  const PoleMap map = pole_map_of(map_xy, "map_xy"), local = pole_map_of(local_xy, "local_xy");
  const bool integer = is_integer(top_arg);
  if (!integer) throw BadInput("top: expected an integer in [1, 1000], got " + show(top_arg));
  // (The range check is the CLI's own: localize_hypotheses() throws `--top must be ...`.)
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(top_arg.ptr()));
  int overflow = 0;
  const long long top_ll = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  const int top = overflow != 0 || top_ll < -1 || top_ll > 1001 ? -1 : static_cast<int>(top_ll);
  if (top < 1 || top > 1000) throw BadInput("--top must be in [1, 1000] (got " + show(index) + ")");
  const std::uint64_t seed = seed_arg(seed_obj, "seed");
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

// amm run's t interval of a mean (core/statistics.h), as (mean, lo, hi).
py::tuple py_t_interval(const py::object& values) {
  const Interval i = t_interval(finite_vector(values, "t_interval: values"));
  return py::make_tuple(i.mean, i.lo, i.hi);
}

// The per-replicate sequences of a statistics call (`what`: its name and argument), each
// finite and non-empty; equal lengths when `same_length`.
std::vector<std::vector<double>> replicate_rows(const py::object& v, const std::string& what, bool same_length) {
  if (!py::isinstance<py::list>(v) && !py::isinstance<py::tuple>(v)) {
    throw BadInput(what + ": expected a list of replicates (each a sequence of numbers), got " + show(v));
  }
  std::vector<std::vector<double>> rows;
  for (const py::handle row : v) {
    rows.push_back(finite_vector(row, what + "[" + std::to_string(rows.size()) + "]"));
    if (rows.back().empty()) throw BadInput(what + "[" + std::to_string(rows.size() - 1) + "] is empty");
    if (same_length && rows.back().size() != rows.front().size())
      throw BadInput(what + "[" + std::to_string(rows.size() - 1) + "] has " + std::to_string(rows.back().size()) +
                     " numbers, " + what + "[0] " + std::to_string(rows.front().size()));
  }
  if (rows.empty()) throw BadInput(what + " has no replicates");
  return rows;
}

int resamples_arg(const py::object& resamples, const std::string& what) {
  if (!is_integer(resamples) || resamples.cast<long long>() < 1 || resamples.cast<long long>() > 10000000) {
    throw BadInput(what + ": resamples: expected an integer in [1, 10000000], got " + show(resamples));
  }
  return static_cast<int>(resamples.cast<long long>());
}

// amm run's paired bootstrap (core/statistics.h) of d[replicate][episode], drawing from
// Rng::stream(seed, stream, 0): with the stream experiment/aggregate.cpp names, the same
// interval `amm run` writes into comparisons.csv for the same differences.
py::tuple py_paired_bootstrap(const py::object& d, const py::object& resamples, const py::object& seed,
                              const py::object& stream) {
  const std::vector<std::vector<double>> rows = replicate_rows(d, "paired_bootstrap: d", false);
  const int n = resamples_arg(resamples, "paired_bootstrap");
  Rng rng = Rng::stream(seed_arg(seed, "paired_bootstrap: seed"), str_arg(stream, "paired_bootstrap: stream"), 0);
  const Interval i = paired_bootstrap(rows, n, rng);
  return py::make_tuple(i.mean, i.lo, i.hi);
}

// amm run's interval of curves over replicates (core/statistics.h replicate_bootstrap:
// the expanded percentile bootstrap of whole replicates) of values[replicate][j], drawing
// from Rng::stream(seed, stream, 0), as a list of (mean, lo, hi) per j. The draws depend
// only on the replicate count and `resamples`, so with the stream experiment/aggregate.cpp
// names ("bootstrap-curves/<layout>/<method>") any statistic j gets the interval `amm run`
// writes for it (its curves.csv packs more statistics per replicate; each is independent).
py::list py_replicate_bootstrap(const py::object& values, const py::object& resamples, const py::object& seed,
                                const py::object& stream) {
  const std::vector<std::vector<double>> rows = replicate_rows(values, "replicate_bootstrap: values", true);
  const int n = resamples_arg(resamples, "replicate_bootstrap");
  Rng rng = Rng::stream(seed_arg(seed, "replicate_bootstrap: seed"), str_arg(stream, "replicate_bootstrap: stream"), 0);
  py::list out;
  for (const Interval& i : replicate_bootstrap(rows, n, rng)) out.append(py::make_tuple(i.mean, i.lo, i.hi));
  return out;
}

}  // namespace

void bind_functions(py::module_& m) {
  m.attr("LOCALIZE_CLI_SEED") = py::int_(kLocalizeCliSeed);

  const py::tuple none;
  m.def("poles", &py_poles, py::arg("scenario") = py::none(), py::arg("env") = "test:3", py::arg("layout") = 0,
        py::kw_only(), py::arg("overrides") = none);
  m.def("scan", &py_scan, py::arg("scenario"), py::arg("env"), py::arg("pose"), py::arg("layout") = 0, py::kw_only(),
        py::arg("overrides") = none);
  m.def("localize", &py_localize, py::arg("map_xy"), py::arg("local_xy"), py::arg("top") = 5,
        py::arg("seed") = kLocalizeCliSeed);
  m.def("methods", [] { return method_names(); });
  m.def(
      "layouts",
      [](const py::object& scenario, const py::object& overrides) {
        std::vector<std::string> names;
        for (const LayoutDef& l : load_scenario(scenario_path(scenario), overrides_arg(overrides)).layouts)
          names.push_back(l.name);
        return names;
      },
      py::arg("scenario") = py::none(), py::kw_only(), py::arg("overrides") = none);
  m.def(
      "_seed", [](const py::object& seed, const std::string& what) { return seed_arg(seed, what); }, py::arg("seed"),
      py::arg("what"));
  m.def("t_interval", &py_t_interval, py::arg("values"));
  m.def("paired_bootstrap", &py_paired_bootstrap, py::arg("d"), py::arg("resamples"), py::arg("seed"),
        py::arg("stream"));
  m.def("replicate_bootstrap", &py_replicate_bootstrap, py::arg("values"), py::arg("resamples"), py::arg("seed"),
        py::arg("stream"));
}

}  // namespace amm::python
