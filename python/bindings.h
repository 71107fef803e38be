// The Python face of trackbench (pybind11). One set of bindings, built twice:
//   * the extension module `trackbench._trackbench` (python/module.cpp), imported by the pure-Python
//     package python/trackbench/;
//   * an embedded module linked into the `trackbench` program (python/embed.cpp), whose
//     interpreter starts only when a scenario lists a .py file under `plugins:`.
// Only python/ includes pybind11 or Python.h.
#pragma once

#include <string>

#include <pybind11/pybind11.h>

namespace trackbench::python {

// Defines every class and function of `_trackbench` in `m`.
void define_trackbench_module(pybind11::module_& m);

// Loads a Python controller file: runs it as a module and adds each trackbench.Controller subclass
// with a `name` to the controller registry (origin: the file). The interpreter must be running;
// takes the GIL. Throws std::runtime_error with one line "FILE:LINE: Error: message".
void load_python_file(const std::string& path);

// For the trackbench program (python/embed.cpp): makes `plugins: [x.py]` work by starting an
// embedded interpreter on first use. Call once at the start of main().
void install_plugin_loader();

}  // namespace trackbench::python
