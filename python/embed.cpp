// The trackbench program's Python: the same bindings as an embedded module, and an interpreter that
// starts the first time a scenario lists a .py file under `plugins:` (a run without one never
// starts it).
#include <pybind11/embed.h>

#include <Python.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "plugins/loader.h"
#include "python/bindings.h"

namespace py = pybind11;
namespace fs = std::filesystem;

PYBIND11_EMBEDDED_MODULE(_trackbench, m) { trackbench::python::define_trackbench_module(m); }

namespace trackbench::python {

namespace {

// The folder that holds the pure-Python package `trackbench`: the build tree's when this program
// runs from the build tree that made it, else the installed one.
std::string package_parent() {
  std::error_code ec;
  if (fs::is_regular_file(fs::path(TRACKBENCH_PYTHON_BUILD_DIR) / "trackbench" / "__init__.py", ec))
    return TRACKBENCH_PYTHON_BUILD_DIR;
  return TRACKBENCH_PYTHON_INSTALL_DIR;
}

bool g_started = false;  // guarded by the plugin loader's lock (plugins/loader.cpp)
std::string g_import_error;

// Starts the interpreter once. The program owns its signals (SIGINT stops a run at the next tick),
// so Python installs no handlers. The package is imported with the embedded module standing in for
// its compiled part; then the GIL is released for good, so that any thread (the workers of
// `trackbench compare`) can take it for a Python controller's step.
void start_interpreter() {
  if (g_started) return;
  g_started = true;
  py::initialize_interpreter(/*init_signal_handlers=*/false);
  try {
    py::module_ sys = py::module_::import("sys");
    sys.attr("path").attr("insert")(0, package_parent());
    sys.attr("modules")["trackbench._trackbench"] = py::module_::import("_trackbench");
    py::module_::import("trackbench");
  } catch (const py::error_already_set& e) {
    g_import_error = std::string("cannot import the trackbench Python package from ") + package_parent() + ": " + e.what();
  }
  (void)PyEval_SaveThread();  // never restored: the interpreter lives until the process ends
}

}  // namespace

void install_plugin_loader() {
  set_python_plugin_loader([](const std::string& path) {
    start_interpreter();
    if (!g_import_error.empty()) throw std::runtime_error(g_import_error);
    load_python_file(path);
  });
}

}  // namespace trackbench::python
