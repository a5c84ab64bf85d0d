// The parts of amm._amm (python/amm_module.cpp): each adds its functions and classes to
// the module.
#pragma once

#include <pybind11/pybind11.h>

namespace amm::python {

// poles, scan, localize, methods, layouts, the statistics (python/functions.cpp).
void bind_functions(pybind11::module_& m);
// EnvCore and PolicyCore (python/env_core.cpp).
void bind_env(pybind11::module_& m);

}  // namespace amm::python
