#include "plugins/loader.h"

#include <dlfcn.h>

#include <filesystem>
#include <mutex>
#include <set>
#include <stdexcept>

#include "plugins/plugin.h"

namespace trackbench {

namespace {

struct LoaderState {
  std::recursive_mutex mutex;  // a Python plugin may load a scenario that lists plugins
  std::set<std::string> loaded;
  PythonPluginLoader python;
};
LoaderState& state() {
  static LoaderState s;
  return s;
}

// Adds the plugin's entries with the plugin file as their origin.
class Registrar final : public PluginRegistrar {
 public:
  explicit Registrar(std::string origin) : origin_(std::move(origin)) {}
  void add_controller(ControllerEntry entry) override {
    entry.origin = origin_;
    trackbench::add_controller(std::move(entry));
  }
  void add_wheel_loop(WheelLoopEntry entry) override {
    entry.origin = origin_;
    trackbench::add_wheel_loop(std::move(entry));
  }

 private:
  std::string origin_;
};

void load_shared_library(const std::string& path) {
  // RTLD_LOCAL: a plugin's symbols (its own copy of trackbench's static code) stay its own.
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    throw std::runtime_error("cannot load plugin: " + std::string(why ? why : "unknown reason"));
  }
  using AbiFn = const char* (*)();
  using RegisterFn = void (*)(PluginRegistrar&);
  auto abi = reinterpret_cast<AbiFn>(dlsym(handle, "trackbench_plugin_abi"));
  auto add = reinterpret_cast<RegisterFn>(dlsym(handle, "trackbench_plugin_register"));
  if (!abi || !add) {
    dlclose(handle);
    throw std::runtime_error(std::string("not a trackbench plugin: no ") +
                             (!abi ? "trackbench_plugin_abi" : "trackbench_plugin_register") +
                             " entry point (define one with TRACKBENCH_PLUGIN, plugins/plugin.h)");
  }
  const std::string theirs = abi();
  if (theirs != TRACKBENCH_PLUGIN_ABI) {
    dlclose(handle);
    throw std::runtime_error("built against " + theirs + "; this is " + TRACKBENCH_PLUGIN_ABI + ": rebuild the plugin");
  }
  // Never closed: the entries' functions live in the library.
  Registrar registrar(path);
  try {
    add(registrar);
  } catch (const std::exception& e) {
    throw std::runtime_error(e.what());
  }
}

}  // namespace

void set_python_plugin_loader(PythonPluginLoader loader) {
  const std::lock_guard<std::recursive_mutex> lock(state().mutex);
  state().python = std::move(loader);
}

bool plugin_loaded(const std::string& path) {
  const std::lock_guard<std::recursive_mutex> lock(state().mutex);
  return state().loaded.count(path) != 0;
}

void load_plugin(const std::string& path) {
  const std::lock_guard<std::recursive_mutex> lock(state().mutex);
  if (state().loaded.count(path)) return;
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".py") {
    if (!state().python)
      throw std::runtime_error("a Python plugin needs trackbench built with Python support (pybind11-dev, "
                               "python3-dev: scripts/setup installs them)");
    state().python(path);
  } else {
    load_shared_library(path);
  }
  state().loaded.insert(path);
}

}  // namespace trackbench
