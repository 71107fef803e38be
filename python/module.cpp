// The extension module trackbench._trackbench, imported by python/trackbench/__init__.py. Importing
// it also makes `plugins: [x.py]` in scenarios loaded from Python run x.py in this interpreter.
#include "plugins/loader.h"
#include "python/bindings.h"

PYBIND11_MODULE(_trackbench, m) {
  trackbench::python::define_trackbench_module(m);
  trackbench::set_python_plugin_loader(&trackbench::python::load_python_file);
}
