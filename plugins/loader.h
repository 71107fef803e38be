// Loading the files a scenario lists under `plugins:`: C++ shared libraries (dlopen) and Python
// files (through the interpreter the program provides, see python/). Only this folder calls dlopen.
#pragma once

#include <functional>
#include <string>

namespace trackbench {

// Loads a plugin file once per process (a second call with the same file does nothing) and adds
// its entries to the registries, each with the file as its origin. `path` is absolute. Throws
// std::runtime_error with one line saying what is wrong (not a plugin, built against another
// trackbench, a name that clashes, a Python error with its file and line).
void load_plugin(const std::string& path);

// Whether `path` has been loaded (by load_plugin) in this process.
bool plugin_loaded(const std::string& path);

// What loads a Python (.py) plugin. The trackbench program and the Python module install one;
// without one a .py plugin is refused with a message that says so.
using PythonPluginLoader = std::function<void(const std::string& path)>;
void set_python_plugin_loader(PythonPluginLoader loader);

}  // namespace trackbench
