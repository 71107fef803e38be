// The extension module trackbench._trackbench, imported by python/trackbench/__init__.py. Importing
// it also makes `plugins: [x.py]` in scenarios loaded from Python run x.py in this interpreter.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "plugins/guard.h"
#include "plugins/loader.h"
#include "python/bindings.h"

namespace {

// At the interpreter's exit (before it finalises): a controller step left running past its
// deadline (plugins/guard.h) was asked to raise SystemExit. Finalising while it still runs would
// crash in it (3.11 ends such a thread by unwinding it through the controller's C++ frames), so
// it gets 2 s to end; one still running then (a long C call) ends the process here, exit 1.
void wait_for_abandoned_steps() {
  for (int i = 0; i < 200 && trackbench::abandoned_controller_calls_running() > 0; ++i) {
    const pybind11::gil_scoped_release release;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (trackbench::abandoned_controller_calls_running() == 0) return;
  pybind11::module_ sys = pybind11::module_::import("sys");
  sys.attr("stdout").attr("flush")();
  sys.attr("stderr").attr("flush")();
  std::fprintf(stderr, "trackbench: a controller step left running past its deadline still runs at exit; the "
                       "process ends without finalising Python (exit 1)\n");
  std::fflush(stderr);
  _exit(1);
}

}  // namespace

PYBIND11_MODULE(_trackbench, m) {
  trackbench::python::define_trackbench_module(m);
  trackbench::set_python_plugin_loader(&trackbench::python::load_python_file);
  pybind11::module_::import("atexit").attr("register")(pybind11::cpp_function(&wait_for_abandoned_steps));
}
