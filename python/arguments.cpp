#include "python/arguments.h"

#include <cmath>
#include <sstream>

#include "app/cli_env.h"
#include "sim/layout.h"

namespace amm::python {

std::string show(const py::handle& v) {
  std::string r = py::repr(v).cast<std::string>();
  if (r.size() > 80) r = r.substr(0, 77) + "...";
  return r;
}

// A str argument: a Python str without NUL bytes (a C++ file name would end there).
std::string str_arg(const py::handle& v, const std::string& what) {
  if (!py::isinstance<py::str>(v)) throw BadInput(what + ": expected a str, got " + show(v));
  std::string s;
  try {
    s = v.cast<std::string>();
  } catch (const py::cast_error&) {  // lone surrogates: no UTF-8 for them
    throw BadInput(what + ": not valid text (it has no UTF-8 encoding): " + show(v));
  }
  if (s.find('\0') != std::string::npos) throw BadInput(what + ": contains a NUL byte: " + show(v));
  return s;
}

// A path argument: a str, bytes or an os.PathLike, as the file system's bytes (os.fsencode:
// a name that is not UTF-8, given as bytes or decoded with surrogateescape, stays the
// same file name).
std::string path_arg(const py::handle& v, const std::string& what) {
  py::bytes raw;
  try {
    py::module_ os = py::module_::import("os");
    raw = os.attr("fsencode")(os.attr("fspath")(v));
  } catch (const py::error_already_set&) {
    throw BadInput(what + ": expected a path (str or os.PathLike), got " + show(v));
  }
  std::string s = raw;
  if (s.find('\0') != std::string::npos) throw BadInput(what + ": contains a NUL byte: " + show(v));
  return s;
}

// `overrides`: "key.path=value" strings, as `amm --set` takes them: a list or tuple of
// str, or one str.
std::vector<std::string> overrides_arg(const py::handle& v) {
  std::vector<std::string> out;
  if (py::isinstance<py::str>(v)) {
    out.push_back(str_arg(v, "overrides"));
    return out;
  }
  if (!py::isinstance<py::list>(v) && !py::isinstance<py::tuple>(v)) {
    throw BadInput("overrides: expected a list of \"key.path=value\" strings, got " + show(v));
  }
  for (const py::handle item : v) out.push_back(str_arg(item, "overrides"));
  return out;
}

// An int or a NumPy integer (scalar or 0-d array), never a bool (Python's or NumPy's), a
// float (however whole), a string or a sized array: what gymnasium's Discrete contains.
bool is_integer(const py::handle& v) {
  if (PyBool_Check(v.ptr())) return false;
  static PyObject* np_bool = py::object(py::module_::import("numpy").attr("bool_")).release().ptr();
  if (PyObject_IsInstance(v.ptr(), np_bool) == 1) return false;
  if (py::isinstance<py::array>(v)) {
    const py::array a = py::reinterpret_borrow<py::array>(v);
    const char kind = a.dtype().kind();
    return a.ndim() == 0 && (kind == 'i' || kind == 'u');
  }
  return PyIndex_Check(v.ptr()) != 0;
}

// A seed: an integer in [0, 2^64).
std::uint64_t seed_arg(const py::handle& v, const std::string& what) {
  const bool integer = is_integer(v);
  if (!integer) throw BadInput(what + ": expected an integer in [0, 2**64), got " + show(v));
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(v.ptr()));
  if (!index) throw py::error_already_set();
  const unsigned long long x = PyLong_AsUnsignedLongLong(index.ptr());
  if (PyErr_Occurred()) {
    PyErr_Clear();
    throw BadInput(what + ": " + show(index) + " is out of range [0, 2**64)");
  }
  return x;
}

Scenario load_scenario(const std::optional<std::string>& path, const std::vector<std::string>& overrides) {
  return path ? load_scenario_file(*path, overrides) : builtin_scenario(overrides);
}

// A scenario argument: None (the built-in quick scenario), a str or an os.PathLike.
std::optional<std::string> scenario_path(const py::object& scenario) {
  if (scenario.is_none()) return std::nullopt;
  return path_arg(scenario, "scenario");
}

// A layout by name ("road") or by index into the scenario's layouts.
const LayoutDef& layout_of(const Scenario& s, const py::object& layout) {
  if (py::isinstance<py::str>(layout)) return pick_layout(s, str_arg(layout, "layout"));
  const bool integer = is_integer(layout);
  if (!integer) throw BadInput("layout: expected a name or an index, got " + show(layout));
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(layout.ptr()));
  int overflow = 0;
  const long long i = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  if (overflow != 0 || i < 0 || i >= static_cast<long long>(s.layouts.size())) {
    throw BadInput("layout: index " + show(index) + " is out of range (the scenario has " +
                   std::to_string(s.layouts.size()) + " layouts)");
  }
  return s.layouts[static_cast<std::size_t>(i)];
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

// A float64 array of numbers (anything np.asarray takes), or a ValueError naming `what`.
py::array_t<double, py::array::c_style> float_array(const py::handle& v, const std::string& what,
                                                    const char* expected) {
  py::object a;
  try {
    a = py::module_::import("numpy").attr("ascontiguousarray")(v, py::arg("dtype") = "float64");
  } catch (const py::error_already_set&) {
    throw BadInput(what + ": expected " + expected + ", got " + show(v));
  }
  return py::array_t<double, py::array::c_style>::ensure(a);
}

std::string shape_text(const py::array& a) {
  std::string t = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) t += (d ? ", " : "") + std::to_string(a.shape(d));
  return t + (a.ndim() == 1 ? ",)" : ")");
}

std::string number_text(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

// An [n, 2] map of (x, y) coordinates, each finite and within kMaxPoleCoordinate, as
// `amm localize` reads its CSV files (poles are stored as floats).
PoleMap pole_map_of(const py::handle& v, const std::string& what) {
  const auto xy = float_array(v, what, "an array of numbers of shape [n, 2] (x, y)");
  if (xy.ndim() != 2 || xy.shape(1) != 2) {
    throw BadInput(what + ": expected an array of shape [n, 2] (x, y), got shape " + shape_text(xy));
  }
  PoleMap map;
  map.poles.resize(static_cast<std::size_t>(xy.shape(0)));
  const double* p = xy.data();
  for (std::size_t i = 0; i < map.poles.size(); ++i) {
    for (int c = 0; c < 2; ++c) {
      const double d = p[2 * i + static_cast<std::size_t>(c)];
      const std::string at = what + "[" + std::to_string(i) + ", " + std::to_string(c) + "] (" + (c ? "y" : "x") + ")";
      if (!std::isfinite(d)) throw BadInput(at + " is not a finite number (" + number_text(d) + ")");
      if (std::fabs(d) > kMaxPoleCoordinate) {
        throw BadInput(at + " = " + number_text(d) +
                       " is out of range (|v| <= 100000 m: poles are stored as floats, which carry that to 4 mm)");
      }
    }
    map.poles[i].x = static_cast<float>(p[2 * i]);
    map.poles[i].y = static_cast<float>(p[2 * i + 1]);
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

// A finite float64 vector from a sequence of numbers (the statistics' inputs).
std::vector<double> finite_vector(const py::handle& v, const std::string& what) {
  py::array_t<double> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 1) throw BadInput(what + ": expected a sequence of numbers, got " + show(v));
  std::vector<double> out(a.data(), a.data() + a.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (!std::isfinite(out[i])) throw BadInput(what + "[" + std::to_string(i) + "] is not finite");
  }
  return out;
}

}  // namespace amm::python
