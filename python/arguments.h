// Arguments of the Python extension (python/amm_module.cpp): every argument arrives as a
// Python object and is checked here, so pybind11 never raises its TypeError; a bad one is
// a BadInput (ValueError in Python) naming it. Also the NumPy arrays the module returns.
//
// Promise: each *_arg and *_of function returns the value its comment names or throws
// BadInput with `what` in the message; no function keeps a reference to its argument.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "config/scenario.h"
#include "core/error.h"
#include "core/geometry.h"
#include "sim/pole_map.h"

namespace amm::python {

namespace py = pybind11;

// Input errors of the library: all become ValueError.
struct BadInput : InputError {
  using InputError::InputError;
};

// repr(v), cut to 80 characters (for messages).
std::string show(const py::handle& v);
// A Python str without NUL bytes (a C++ file name would end there).
std::string str_arg(const py::handle& v, const std::string& what);
// A str, bytes or an os.PathLike, as the file system's bytes (os.fsencode).
std::string path_arg(const py::handle& v, const std::string& what);
// "key.path=value" strings, as `amm --set` takes them: a list or tuple of str, or one str.
std::vector<std::string> overrides_arg(const py::handle& v);
// An int or a NumPy integer (scalar or 0-d array), never a bool, a float, a string or a
// sized array: what gymnasium's Discrete contains.
bool is_integer(const py::handle& v);
// An integer in [0, 2^64).
std::uint64_t seed_arg(const py::handle& v, const std::string& what);
// The scenario file at `path` with `overrides`, or the built-in quick scenario.
Scenario load_scenario(const std::optional<std::string>& path, const std::vector<std::string>& overrides = {});
// None (the built-in quick scenario), a str or an os.PathLike.
std::optional<std::string> scenario_path(const py::object& scenario);
// A layout by name ("road") or by index into the scenario's layouts.
const LayoutDef& layout_of(const Scenario& s, const py::object& layout);
// A float64 array of numbers (anything np.asarray takes).
py::array_t<double, py::array::c_style> float_array(const py::handle& v, const std::string& what, const char* expected);
// An [n, 2] map of finite (x, y) coordinates within kMaxPoleCoordinate.
PoleMap pole_map_of(const py::handle& v, const std::string& what);
// A finite float64 vector from a sequence of numbers.
std::vector<double> finite_vector(const py::handle& v, const std::string& what);
// "(3, 2)": an array's shape as NumPy prints it.
std::string shape_text(const py::array& a);
// A double with 17 significant digits.
std::string number_text(double v);

template <class T>
py::array_t<T> vector_array(std::size_t n) {
  return py::array_t<T>(static_cast<py::ssize_t>(n));
}
py::array_t<double> matrix(std::size_t rows, std::size_t cols);
// [n, 2] float64: the poles' (x, y).
py::array_t<double> poles_array(const PoleMap& map);
// float64 [3]: x, y (m), heading (degrees).
py::array_t<double> pose_array(const Pose2& pose);

}  // namespace amm::python
