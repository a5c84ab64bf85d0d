// The Python extension amm._amm (docs/PYTHON.md): the library's tools as functions
// (python/functions.cpp), and the C++ half of amm.Env (EnvCore) with the built-in
// planners as policies (PolicyCore) (python/env_core.cpp).
//
// Every call goes to the library; nothing here re-implements it. Errors of bad input
// (scenario, layout, environment, pose, action, model, map files) are ValueError with the
// library's message; so are arguments of the wrong type (python/arguments.h).
#include <pybind11/pybind11.h>

#include <cstring>

#include "core/error.h"
#include "python/bindings.h"
#include "render/canvas.h"

namespace py = pybind11;

namespace {

// Sets the Python error `type` with `what` as its message: a message quoting bytes that are
// not UTF-8 (a file name) keeps them as \xNN escapes instead of losing the whole message.
void raise_with_message(PyObject* type, const char* what) {
  PyObject* text = PyUnicode_DecodeUTF8(what, static_cast<Py_ssize_t>(std::strlen(what)), "backslashreplace");
  if (!text) return;  // the decode's own error is set (out of memory)
  PyErr_SetObject(type, text);
  Py_DECREF(text);
}

}  // namespace

PYBIND11_MODULE(_amm, m) {
  m.doc() = "amm: the C++ core of the Python module (docs/PYTHON.md)";

  // By value: pybind11's translator type is void (*)(std::exception_ptr).
  py::register_exception_translator([](std::exception_ptr p) {  // NOLINT(performance-unnecessary-value-param)
    try {
      if (p) std::rethrow_exception(p);
    } catch (const amm::InputError& e) {
      raise_with_message(PyExc_ValueError, e.what());
    } catch (const amm::RenderError& e) {
      raise_with_message(PyExc_RuntimeError, e.what());
    }
  });

  amm::python::bind_functions(m);
  amm::python::bind_env(m);
}
