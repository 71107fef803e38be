// The trackbench program's Python: the same bindings as an embedded module, and an interpreter that
// starts the first time a scenario lists a .py file under `plugins:` (a run without one never
// starts it).
#include <pybind11/embed.h>

#include <Python.h>

#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/error.h"
#include "plugins/loader.h"
#include "python/bindings.h"
#include "sim/install_paths.h"

namespace py = pybind11;
namespace fs = std::filesystem;

PYBIND11_EMBEDDED_MODULE(_trackbench, m) { trackbench::python::define_trackbench_module(m); }

namespace trackbench::python {

namespace {

// The folder that holds the pure-Python package `trackbench`: the installed one, at a path relative
// to the program (python/CMakeLists.txt), else the build tree's (its marker names it). Missing:
// InstallError naming each folder looked in.
std::string package_parent() {
  std::vector<std::string> looked;
  std::error_code ec;
  auto holds_package = [&](const fs::path& dir) {
    looked.push_back(dir.lexically_normal().string());
    return fs::is_regular_file(dir / "trackbench" / "__init__.py", ec);
  };
  std::istringstream relative(TRACKBENCH_PYTHON_FROM_PROGRAM);
  for (std::string rel; std::getline(relative, rel, ':');) {
    const fs::path dir = (fs::path(binary_dir()) / rel).lexically_normal();
    if (holds_package(dir)) return dir.string();
  }
  if (const auto tree = find_build_tree(); tree && !tree->python_dir.empty() && holds_package(tree->python_dir))
    return tree->python_dir;
  std::string where;
  for (const auto& l : looked) where += (where.empty() ? "" : ", ") + l;
  throw InstallError("missing installed Python package trackbench (trackbench/__init__.py): looked in " + where +
                     "; reinstall trackbench");
}

bool g_started = false;  // guarded by the plugin loader's lock (plugins/loader.cpp)
std::string g_package_parent;
std::string g_import_error;

// Starts the interpreter once. The program owns its signals (SIGINT stops a run at the next tick),
// so Python installs no handlers. The package is imported with the embedded module standing in for
// its compiled part; then the GIL is released for good, so that any thread (the workers of
// `trackbench compare`) can take it for a Python controller's step.
void start_interpreter() {
  if (g_started) return;
  g_package_parent = package_parent();  // before the interpreter: a missing package starts nothing
  g_started = true;
  py::initialize_interpreter(/*init_signal_handlers=*/false);
  try {
    py::module_ sys = py::module_::import("sys");
    sys.attr("path").attr("insert")(0, g_package_parent);
    sys.attr("modules")["trackbench._trackbench"] = py::module_::import("_trackbench");
    py::module_::import("trackbench");
  } catch (const py::error_already_set& e) {
    g_import_error = "cannot import the trackbench Python package from " + g_package_parent + ": " + e.what();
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
