// Writing a controller plugin: a shared library, built against find_package(trackbench), that
// adds controllers (and inner wheel loops) to trackbench when a scenario lists it under
// `plugins:`. The whole interface is the registrar below and one macro:
//
//   #include <trackbench/plugins/plugin.h>
//   TRACKBENCH_PLUGIN(registrar) { registrar.add_controller(my_controller_entry()); }
//
// An entry is the same ControllerEntry a built-in has (controllers/controller.h): a name, the
// specs of its scenario keys (validated like a built-in's), an optional cross-key check and a
// create function. The plugin is never unloaded, so the entry's functions stay valid.
// docs/writing-a-controller.md walks through a complete example (examples/plugin/).
#pragma once

#include "controllers/controller.h"
#include "plugins/plugin_abi.h"

namespace trackbench {

class PluginRegistrar {
 public:
  virtual ~PluginRegistrar() = default;
  // Each throws std::invalid_argument for a name that a built-in or another plugin has.
  virtual void add_controller(ControllerEntry entry) = 0;
  virtual void add_wheel_loop(WheelLoopEntry entry) = 0;
};

}  // namespace trackbench

// The loader compares the ABI text the plugin was compiled with against its own and refuses a
// plugin built against another trackbench (the types above would not match).
#define TRACKBENCH_PLUGIN(registrar)                                                              \
  extern "C" __attribute__((visibility("default"))) const char* trackbench_plugin_abi() {        \
    return TRACKBENCH_PLUGIN_ABI;                                                                 \
  }                                                                                               \
  extern "C" __attribute__((visibility("default"))) void trackbench_plugin_register(            \
      ::trackbench::PluginRegistrar& registrar)
