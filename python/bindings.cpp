// The bindings of trackbench's C++ faces (Scenario, run_scenario, Simulation, Controller,
// ParamSpec, the value types), one to one and with the C++ names, and the loader of Python
// controller files. No logic of its own beyond translating types and errors.
#include "python/bindings.h"

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <Python.h>

#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "controllers/controller.h"
#include "core/error.h"
#include "core/params.h"
#include "core/plant.h"
#include "core/types.h"
#include "plugins/guard.h"
#include "plugins/loader.h"
#include "sim/run.h"
#include "sim/scenario.h"
#include "sim/simulation.h"

namespace py = pybind11;
namespace fs = std::filesystem;

namespace trackbench::python {

namespace {

// ---- values -------------------------------------------------------------------------------------

py::object to_python(const ParamValue& v) {
  return std::visit([](const auto& x) -> py::object { return py::cast(x); }, v);
}

py::dict to_python(const ParamSet& set) {
  py::dict d;
  for (const auto& [key, value] : set.values()) d[py::str(key)] = to_python(value);
  return d;
}

// A ParamValue of `type` from a Python value (a default in a Param spec); throws py::cast_error.
ParamValue from_python(const py::handle& h, ParamType type) {
  switch (type) {
    case ParamType::kNumber:
      if (py::isinstance<py::bool_>(h)) throw py::cast_error("expected a number, got a bool");
      return h.cast<double>();
    case ParamType::kInteger:
      if (py::isinstance<py::bool_>(h) || !py::isinstance<py::int_>(h)) throw py::cast_error("expected an int");
      return h.cast<std::int64_t>();
    case ParamType::kBool:
      if (!py::isinstance<py::bool_>(h)) throw py::cast_error("expected a bool");
      return h.cast<bool>();
    case ParamType::kString:
      if (!py::isinstance<py::str>(h)) throw py::cast_error("expected a str");
      return h.cast<std::string>();
    case ParamType::kNumberList: return h.cast<NumberList>();
    case ParamType::kNumberMatrix: return h.cast<NumberMatrix>();
    case ParamType::kStringList: return h.cast<StringList>();
  }
  throw py::cast_error("unknown parameter type");
}

std::string text_of(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// ---- Python errors as one line --------------------------------------------------------------------

struct PyLocation {
  std::string file;
  long line = 0;
  std::string function;
};

// The frame to blame: the deepest one in `prefer_file` (the user's file), else the deepest one.
std::optional<PyLocation> location_of(const py::error_already_set& e, const std::string& prefer_file) {
  std::optional<PyLocation> deepest, preferred;
  try {
    for (py::object tb = py::reinterpret_borrow<py::object>(e.trace()); tb && !tb.is_none(); tb = tb.attr("tb_next")) {
      const py::object code = tb.attr("tb_frame").attr("f_code");
      PyLocation loc{code.attr("co_filename").cast<std::string>(), tb.attr("tb_lineno").cast<long>(),
                     code.attr("co_name").cast<std::string>()};
      if (loc.file == prefer_file) preferred = loc;
      deepest = loc;
    }
  } catch (const py::error_already_set&) {
  }
  return preferred ? preferred : deepest;
}

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

// "ZeroDivisionError: float division by zero"
std::string describe_exception(const py::error_already_set& e) {
  std::string type = "Error";
  std::string what;
  try {
    type = py::str(e.type().attr("__name__")).cast<std::string>();
    if (e.matches(PyExc_SyntaxError) && py::hasattr(e.value(), "msg") && !e.value().attr("msg").is_none())
      what = py::str(e.value().attr("msg")).cast<std::string>();
    else
      what = py::str(e.value()).cast<std::string>();
  } catch (const py::error_already_set&) {
  }
  return one_line(what.empty() ? type : type + ": " + what);
}

// "FILE:LINE: Type: message" for an error while loading `path` (a syntax error names its own line).
std::string load_error_line(const py::error_already_set& e, const std::string& path) {
  std::string where = path;
  try {
    if (e.matches(PyExc_SyntaxError)) {
      const py::object v = e.value();
      if (!v.attr("filename").is_none()) where = py::str(v.attr("filename")).cast<std::string>();
      if (!v.attr("lineno").is_none()) where += ":" + py::str(v.attr("lineno")).cast<std::string>();
      return where + ": " + describe_exception(e);
    }
  } catch (const py::error_already_set&) {
  }
  if (const auto loc = location_of(e, path)) where = loc->file + ":" + std::to_string(loc->line);
  return where + ": " + describe_exception(e);
}

// The file and first line of a Python function or class (for messages about what it returned).
std::string definition_of(const py::handle& obj) {
  try {
    py::object f = py::reinterpret_borrow<py::object>(obj);
    if (py::hasattr(f, "__func__")) f = f.attr("__func__");
    if (py::hasattr(f, "__code__")) {
      const py::object code = f.attr("__code__");
      return code.attr("co_filename").cast<std::string>() + ":" + py::str(code.attr("co_firstlineno")).cast<std::string>();
    }
    const py::object inspect = py::module_::import("inspect");
    const std::string file = inspect.attr("getsourcefile")(f).cast<std::string>();
    return file + ":" + py::str(inspect.attr("getsourcelines")(f)[py::int_(1)]).cast<std::string>();
  } catch (const py::error_already_set&) {
    return "<python>";
  }
}

// ---- a controller written in Python ---------------------------------------------------------------

// The Python types a step() may return; looked up once, never released (the registry and the
// controllers outlive any order of destruction at exit).
struct CommandTypes {
  py::handle twist, wheels;
};
const CommandTypes& command_types() {
  static const CommandTypes types = [] {
    const py::module_ m = py::module_::import("trackbench");
    return CommandTypes{m.attr("Twist").cast<py::object>().release(), m.attr("WheelSpeeds").cast<py::object>().release()};
  }();
  return types;
}

class PyController final : public Controller {
 public:
  // With the GIL held.
  PyController(py::object instance, std::string name, std::string origin)
      : instance_(std::move(instance)), name_(std::move(name)), origin_(std::move(origin)) {
    step_ = instance_.attr("step");
    reset_ = instance_.attr("reset");
    (void)command_types();
    py::object h = py::getattr(instance_, "preview_horizon_s", py::float_(0.0));
    try {
      if (PyCallable_Check(h.ptr())) h = h();
      horizon_s_ = h.cast<double>();
    } catch (const py::error_already_set& e) {
      throw std::runtime_error(prefix("preview_horizon_s") + describe_exception(e));
    } catch (const py::cast_error&) {
      throw std::runtime_error(prefix("preview_horizon_s") + "expected a float");
    }
    if (!std::isfinite(horizon_s_) || horizon_s_ < 0.0)
      throw std::runtime_error(prefix("preview_horizon_s") + "expected a finite number >= 0, got " + text_of(horizon_s_));
  }
  ~PyController() override {
    const py::gil_scoped_acquire gil;
    step_ = py::object();
    reset_ = py::object();
    instance_ = py::object();
  }
  PyController(const PyController&) = delete;
  PyController& operator=(const PyController&) = delete;

  void reset(const Observation& first) override {
    const py::gil_scoped_acquire gil;
    try {
      reset_(py::cast(first, py::return_value_policy::copy));
    } catch (const py::error_already_set& e) {
      throw ControllerFailure(failure(e));
    }
  }

  Command step(const Observation& obs) override {
    const py::gil_scoped_acquire gil;
    py::object r;
    try {
      r = step_(py::cast(obs, py::return_value_policy::copy));
    } catch (const py::error_already_set& e) {
      throw ControllerFailure(failure(e));
    }
    const CommandTypes& types = command_types();
    if (py::isinstance(r, types.twist)) {
      const Twist2 t = r.cast<Twist2>();
      if (!std::isfinite(t.v) || !std::isfinite(t.omega))
        throw ControllerFailure(prefix() + "step() returned a non-finite command (" +
                                (!std::isfinite(t.v) ? "v = " + text_of(t.v) : "omega = " + text_of(t.omega)) + ")");
      return Command::from_twist(t);
    }
    if (py::isinstance(r, types.wheels)) {
      const WheelSpeeds w = r.cast<WheelSpeeds>();
      if (!std::isfinite(w.left) || !std::isfinite(w.right))
        throw ControllerFailure(prefix() + "step() returned a non-finite command (" +
                                (!std::isfinite(w.left) ? "left = " + text_of(w.left) : "right = " + text_of(w.right)) +
                                ")");
      return Command::from_wheels(w);
    }
    throw ControllerFailure(prefix() + "step() returned " + py::str(py::type::handle_of(r).attr("__name__")).cast<std::string>() +
                            ", expected trackbench.Twist or trackbench.WheelSpeeds");
  }

  double preview_horizon_s() const override { return horizon_s_; }

 private:
  // "controller 'py_polar' (/abs/polar.py:31 in step): "
  std::string prefix(const char* function = "step") const {
    return "controller '" + name_ + "' (" + definition_of(instance_.attr(function)) + " in " + function + "): ";
  }
  std::string failure(const py::error_already_set& e) const {
    std::string where = origin_;
    if (const auto loc = location_of(e, origin_)) where = loc->file + ":" + std::to_string(loc->line) + " in " + loc->function;
    return "controller '" + name_ + "' (" + where + "): " + describe_exception(e);
  }

  py::object instance_, step_, reset_;
  std::string name_, origin_;
  double horizon_s_ = 0.0;
};

py::object make_setup(const ControllerSetup& setup) { return py::cast(setup, py::return_value_policy::copy); }

// A Python Controller instance handed to Simulation(controller=...).
std::unique_ptr<Controller> wrap_instance(const py::object& instance) {
  const auto cls = py::reinterpret_borrow<py::object>(py::type::handle_of(instance));
  const py::object name = py::getattr(instance, "name", py::none());
  std::string origin = "<python>";
  try {
    origin = py::module_::import("inspect").attr("getsourcefile")(cls).cast<std::string>();
  } catch (const std::exception&) {
  }
  return std::make_unique<PyController>(
      instance, py::isinstance<py::str>(name) ? name.cast<std::string>() : cls.attr("__name__").cast<std::string>(), origin);
}

// ---- loading a Python controller file -------------------------------------------------------------

ControllerEntry entry_of_class(const py::handle& cls, const std::string& path) {
  const std::string cls_name = cls.attr("__name__").cast<std::string>();
  const std::string where = definition_of(cls) + ": class " + cls_name + ": ";
  ControllerEntry e;
  e.name = cls.attr("name").cast<std::string>();
  e.origin = path;
  const py::object summary = py::getattr(cls, "summary", py::none());
  if (py::isinstance<py::str>(summary)) e.summary = summary.cast<std::string>();
  const py::object params = py::getattr(cls, "params", py::list());
  std::size_t i = 0;
  for (const py::handle p : params) {
    const std::string at = where + "params[" + std::to_string(i++) + "]: ";
    if (!py::isinstance<ParamSpec>(p)) throw std::runtime_error(at + "expected a trackbench.Param, got " +
                                                                py::str(py::type::handle_of(p).attr("__name__")).cast<std::string>());
    const ParamSpec spec = p.cast<ParamSpec>();
    for (const auto& other : e.params)
      if (other.key == spec.key) throw std::runtime_error(at + "'" + spec.key + "' is declared twice");
    if (spec.default_value)
      if (const auto problem = check_value(spec, *spec.default_value))
        throw std::runtime_error(at + spec.key + ": default: " + *problem);
    e.params.push_back(spec);
  }
  const py::object check = py::getattr(cls, "check", py::none());
  if (!check.is_none()) {
    const py::handle fn = check.inc_ref();  // kept for the life of the process, like the entry
    e.check = [fn, path](const ParamSet& set) -> std::string {
      const py::gil_scoped_acquire gil;
      try {
        const py::object r = fn(to_python(set));
        return r.is_none() ? std::string() : r.cast<std::string>();
      } catch (const py::error_already_set& err) {
        const auto loc = location_of(err, path);
        return "check() failed at " + (loc ? loc->file + ":" + std::to_string(loc->line) : path) + " with " +
               describe_exception(err);
      } catch (const py::cast_error&) {
        return "check() must return a str (\"key: message\") or None";
      }
    };
  }
  const py::handle type = cls.inc_ref();  // never released (see above)
  const std::string name = e.name;
  e.create = [type, name, path](const ParamSet& set, const ControllerSetup& setup) -> std::unique_ptr<Controller> {
    const py::gil_scoped_acquire gil;
    try {
      return std::make_unique<PyController>(type(to_python(set), make_setup(setup)), name, path);
    } catch (const py::error_already_set& err) {
      throw std::runtime_error(load_error_line(err, path));
    }
  };
  return e;
}

}  // namespace

void load_python_file(const std::string& path) {
  const py::gil_scoped_acquire gil;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw std::runtime_error(path + ": no such file");
  static int counter = 0;
  std::string module_name = "trackbench_plugin_" + std::to_string(++counter) + "_";
  for (char c : fs::path(path).stem().string()) module_name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  py::module_ sys = py::module_::import("sys");
  py::object module;
  std::vector<ControllerEntry> entries;
  try {
    const py::module_ util = py::module_::import("importlib.util");
    const py::object base = py::module_::import("trackbench").attr("Controller");
    const py::object spec = util.attr("spec_from_file_location")(module_name, path);
    module = util.attr("module_from_spec")(spec);
    sys.attr("modules")[py::str(module_name)] = module;
    spec.attr("loader").attr("exec_module")(module);
    for (const auto& item : module.attr("__dict__").cast<py::dict>()) {
      const py::handle v = item.second;
      if (!PyType_Check(v.ptr()) || v.is(base) || !PyObject_IsSubclass(v.ptr(), base.ptr())) continue;
      if (py::str(v.attr("__module__")).cast<std::string>() != module_name) continue;  // imported, not defined here
      if (!py::isinstance<py::str>(py::getattr(v, "name", py::none()))) continue;
      entries.push_back(entry_of_class(v, path));
    }
  } catch (const py::error_already_set& e) {
    if (sys.attr("modules").contains(py::str(module_name))) sys.attr("modules").attr("pop")(py::str(module_name));
    throw std::runtime_error(load_error_line(e, path));
  }
  if (entries.empty())
    throw std::runtime_error(path + ": defines no subclass of trackbench.Controller with a `name` attribute");
  for (auto& entry : entries) {
    const std::string name = entry.name;
    // Its code runs on a thread of its own, with a deadline on reset and step (plugins/guard.h).
    // Its ControllerFailures already name the class, file and line. The caller may hold the GIL
    // (the module's Simulation, a scenario loaded from Python): it lets go of it while it waits,
    // or the worker could never take it.
    GuardSettings guard{"controller '" + name + "' (" + path + ")", false,
                        [](const std::function<void()>& wait) {
                          if (PyGILState_Check()) {
                            const py::gil_scoped_release release;
                            wait();
                          } else {
                            wait();
                          }
                        },
                        [](std::thread::native_handle_type worker) {
                          // From a thread of its own: taking the GIL waits for as long as the
                          // stuck step holds it. The exception is raised at the step's next
                          // bytecode (not inside a long C call such as one time.sleep).
                          std::thread([worker] {
                            const PyGILState_STATE held = PyGILState_Ensure();
                            (void)PyThreadState_SetAsyncExc(static_cast<unsigned long>(worker), PyExc_SystemExit);
                            PyGILState_Release(held);
                          }).detach();
                        }};
    entry = guard_controller_entry(std::move(entry), std::move(guard));
    try {
      add_controller(std::move(entry));
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(path + ": controller '" + name + "': " + e.what());
    }
  }
}

namespace {

// ---- scenario errors ----------------------------------------------------------------------------

// The module's exception types, created with the module and never released (see CommandTypes).
py::object* g_scenario_error = nullptr;
py::object* g_controller_error = nullptr;

// Raises trackbench.ScenarioError from "FILE:LINE: key: message" or "--set k=v: key: message".
void raise_scenario_error(const std::string& text) {
  py::object file = py::none(), line = py::none(), key = py::none();
  std::string message = text;
  static const std::regex with_line(R"(^(.*?):(\d+): ([^ :][^:]*?): (.*)$)");
  static const std::regex with_set(R"(^(--set [^:]*?|--entry [^:]*?): ([^ :][^:]*?): (.*)$)");
  static const std::regex file_only(R"(^([^:]+?): (.*)$)");
  std::smatch m;
  if (std::regex_match(text, m, with_set)) {
    file = py::str(m[1].str());
    key = py::str(m[2].str());
    message = m[3].str();
  } else if (std::regex_match(text, m, with_line)) {
    file = py::str(m[1].str());
    line = py::int_(std::stol(m[2].str()));
    key = py::str(m[3].str());
    message = m[4].str();
  } else if (std::regex_match(text, m, file_only)) {
    file = py::str(m[1].str());
    message = m[2].str();
  }
  py::object err = (*g_scenario_error)(py::str(text));
  err.attr("file") = file;
  err.attr("line") = line;
  err.attr("key") = key;
  err.attr("message") = py::str(message);
  PyErr_SetObject(g_scenario_error->ptr(), err.ptr());
}

std::vector<Override> to_overrides(const std::optional<py::dict>& overrides) {
  std::vector<Override> out;
  if (!overrides) return out;
  const py::module_ json = py::module_::import("json");
  for (const auto& [k, v] : *overrides) {
    // A Python value becomes its YAML flow text: strings as given, the rest as JSON (a YAML subset).
    const std::string value =
        py::isinstance<py::str>(v) ? v.cast<std::string>() : json.attr("dumps")(v).cast<std::string>();
    out.push_back({py::str(k).cast<std::string>(), value});
  }
  return out;
}

Scenario load_scenario_py(const std::string& path, const std::optional<py::dict>& overrides,
                          const std::optional<std::string>& entry) {
  const std::vector<Override> o = to_overrides(overrides);
  return load_scenario(path, o, entry.value_or(""));
}

// The loader reads files: the text goes to a temporary file, in base_dir when given (so that
// relative paths in it resolve there), else in a new temporary folder; removed after loading.
// Messages name the text as "<text>".
Scenario load_scenario_text_py(const std::string& text, const std::optional<py::dict>& overrides,
                               const std::optional<std::string>& base_dir, const std::optional<std::string>& entry) {
  const std::vector<Override> o = to_overrides(overrides);
  fs::path dir;
  bool own_dir = false;
  if (base_dir) {
    dir = fs::absolute(*base_dir);
  } else {
    std::string tmpl = (fs::temp_directory_path() / "trackbench-text-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("cannot create a temporary folder in " + fs::temp_directory_path().string());
    dir = tmpl;
    own_dir = true;
  }
  std::string file_tmpl = (dir / ".trackbench-text-XXXXXX.yaml").string();
  const int fd = mkstemps(file_tmpl.data(), 5);
  if (fd < 0) throw std::runtime_error("cannot create a temporary file in " + dir.string());
  const fs::path file = file_tmpl;
  {
    const ssize_t n = ::write(fd, text.data(), text.size());
    ::close(fd);
    if (n != static_cast<ssize_t>(text.size())) throw std::runtime_error("cannot write " + file.string());
  }
  const auto cleanup = [&] {
    std::error_code ec;
    fs::remove(file, ec);
    if (own_dir) fs::remove_all(dir, ec);
  };
  try {
    Scenario sc = load_scenario(file.string(), o, entry.value_or(""));
    cleanup();
    sc.source_path = "<text>";
    return sc;
  } catch (const ConfigError& e) {
    cleanup();
    std::string message = e.what();
    for (std::size_t at; (at = message.find(file.string())) != std::string::npos;)
      message.replace(at, file.string().size(), "<text>");
    throw ConfigError(message);
  } catch (...) {
    cleanup();
    throw;
  }
}

// ---- runs ---------------------------------------------------------------------------------------

std::vector<std::string> csv_columns() {
  std::vector<std::string> out;
  std::string header = trajectory_csv_header();
  std::stringstream s(header.substr(0, header.find('\n')));
  for (std::string c; std::getline(s, c, ',');) out.push_back(c);
  return out;
}

// One value per trajectory.csv column, in its order (sim/run.cpp writes the same list); NaN where a
// run without odometry leaves a cell blank.
void append_values(std::vector<std::vector<double>>& cols, const TickRecord& r) {
  const double nan = std::nan("");
  const double values[] = {r.t,
                           r.has_pose ? r.pose.x : nan,
                           r.has_pose ? r.pose.y : nan,
                           r.has_pose ? r.pose.theta : nan,
                           r.reference.pose.x,
                           r.reference.pose.y,
                           r.reference.pose.theta,
                           r.reference.twist.v,
                           r.reference.twist.omega,
                           r.twist_cmd.v,
                           r.twist_cmd.omega,
                           r.wheels_cmd.left,
                           r.wheels_cmd.right,
                           r.wheels.left,
                           r.wheels.right,
                           r.u.left,
                           r.u.right,
                           r.has_pose ? r.error.ex : nan,
                           r.has_pose ? r.error.ey : nan,
                           r.has_pose ? r.error.norm : nan,
                           r.has_pose ? r.error.heading : nan,
                           r.torque.left,
                           r.torque.right};
  for (std::size_t i = 0; i < cols.size(); ++i) cols[i].push_back(values[i]);
}

py::array_t<double> to_numpy(std::vector<double>&& v) {
  auto* owned = new std::vector<double>(std::move(v));
  const py::capsule owner(owned, [](void* ptr) { delete static_cast<std::vector<double>*>(ptr); });
  return py::array_t<double>(static_cast<py::ssize_t>(owned->size()), owned->data(), owner);
}

struct PyRunResult {
  std::string status, message;
  std::int64_t ticks = 0;
  double wall_time_s = 0.0;
  py::dict metrics, log;
};

PyRunResult run_py(const Scenario& scenario, const std::optional<std::string>& out, bool log) {
  const std::vector<std::string> names = csv_columns();
  std::vector<std::vector<double>> cols(names.size());
  for (auto& c : cols) c.reserve(static_cast<std::size_t>(std::max<std::int64_t>(scenario.ticks(), 0)));
  std::atomic<bool> stop{false};
  PyObject *err_type = nullptr, *err_value = nullptr, *err_trace = nullptr;
  RunOptions options;
  if (out) options.out_dir = *out;
  options.stop = &stop;
  std::int64_t n = 0;
  options.on_tick = [&](const Simulation&, const TickRecord& rec) {
    if (log) append_values(cols, rec);
    // Ctrl-C: Python's handler only sets a flag; look at it every 100 ticks (about 1 s of
    // simulated time at 10 ms, a few ms of wall time) and stop the run at the next tick.
    if (++n % 100 != 0 || stop.load()) return;
    const py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      PyErr_Fetch(&err_type, &err_value, &err_trace);
      stop.store(true);
    }
  };
  RunResult result;
  {
    const py::gil_scoped_release release;
    result = run_scenario(scenario, options);
  }
  if (err_type) {
    PyErr_Restore(err_type, err_value, err_trace);
    throw py::error_already_set();
  }
  PyRunResult r;
  r.status = result.status;
  r.message = result.message;
  r.ticks = result.ticks;
  r.wall_time_s = result.wall_time_s;
  for (const auto& [k, v] : result.metrics) r.metrics[py::str(k)] = v;
  if (log)
    for (std::size_t i = 0; i < names.size(); ++i) r.log[py::str(names[i])] = to_numpy(std::move(cols[i]));
  return r;
}

// ---- Simulation, tick by tick -------------------------------------------------------------------

// Remembers the observation its controller saw last (the noisy one the controller acts on).
class ObservingController final : public Controller {
 public:
  explicit ObservingController(std::unique_ptr<Controller> inner) : inner_(std::move(inner)) {}
  void reset(const Observation& first) override {
    last_ = first;
    inner_->reset(first);
  }
  Command step(const Observation& obs) override {
    last_ = obs;
    return inner_->step(obs);
  }
  double preview_horizon_s() const override { return inner_->preview_horizon_s(); }
  const Observation& last() const { return last_; }

 private:
  std::unique_ptr<Controller> inner_;
  Observation last_;
};

class PySimulation {
 public:
  PySimulation(const Scenario& scenario, const py::object& controller)
      : scenario_(std::make_unique<Scenario>(scenario)) {
    const ControllerSetup setup = controller_setup(*scenario_);
    std::unique_ptr<Controller> c;
    if (controller.is_none()) {
      const ControllerEntry* entry = find_controller(scenario_->controller.choice);
      if (!entry) throw std::invalid_argument("no controller named '" + scenario_->controller.choice + "'");
      c = entry->create(scenario_->controller.params, setup);
    } else {
      if (!py::isinstance(controller, py::module_::import("trackbench").attr("Controller")))
        throw py::type_error("controller: expected a trackbench.Controller instance");
      c = wrap_instance(controller);
    }
    auto observing = std::make_unique<ObservingController>(std::move(c));
    observer_ = observing.get();
    sim_ = std::make_unique<Simulation>(*scenario_, nullptr, std::move(observing));
  }
  TickRecord tick() {
    if (sim_->done()) throw py::stop_iteration("Simulation.tick: the scenario has ended (done is True)");
    last_ = sim_->tick();
    return *last_;
  }
  bool done() const { return sim_->done(); }
  double time_s() const { return sim_->time_s(); }
  std::int64_t ticks_done() const { return sim_->ticks_done(); }
  const Observation& observation() const { return observer_->last(); }
  // The plant's measurement now (the true pose, before sensor noise) and the reference at t.
  PlantMeasurement measurement() { return sim_->plant().measure(); }
  ReferenceSample reference_at(double t) const { return sim_->trajectory().sample(t); }
  std::optional<TickRecord> record() const { return last_; }
  const Scenario& scenario() const { return *scenario_; }

 private:
  std::unique_ptr<Scenario> scenario_;  // a copy: the Simulation refers to it
  ObservingController* observer_ = nullptr;
  std::unique_ptr<Simulation> sim_;
  std::optional<TickRecord> last_;
};

// ---- Param specs from Python -------------------------------------------------------------------

ParamSpec with_bounds(ParamSpec s, std::optional<double> gt, std::optional<double> ge, std::optional<double> lt,
                      std::optional<double> le) {
  if (gt) (void)std::move(s).greater_than(*gt);  // in place
  if (ge) (void)std::move(s).at_least(*ge);  // in place
  if (lt) (void)std::move(s).less_than(*lt);  // in place
  if (le) (void)std::move(s).at_most(*le);  // in place
  return s;
}

ParamSpec finish(ParamSpec s, bool optional) {
  if (optional) (void)std::move(s).optional_key();  // in place
  return s;
}

template <typename T>
std::string repr_fields(const char* name, std::initializer_list<std::pair<const char*, double>> fields) {
  std::string out = std::string("trackbench.") + name + "(";
  bool first = true;
  for (const auto& [k, v] : fields) {
    out += (first ? "" : ", ") + std::string(k) + "=" + py::repr(py::float_(v)).cast<std::string>();
    first = false;
  }
  return out + ")";
}

}  // namespace

void define_trackbench_module(py::module_& m) {
  m.doc() = "trackbench's C++ core (see the trackbench package for the documented API)";

  // Errors.
  g_scenario_error = new py::object(py::exception<ConfigError>(m, "ScenarioError", PyExc_ValueError));
  g_scenario_error->attr("__doc__") =
      "A scenario that cannot be loaded: the loader's one line 'FILE:LINE: key: message', with the parts as "
      "attributes file, line (int or None), key and message.";
  g_controller_error = new py::object(py::exception<ControllerFailure>(m, "ControllerError", PyExc_RuntimeError));
  g_controller_error->attr("__doc__") =
      "A controller failed during a tick (a Python exception, a wrong return type, a non-finite command); the "
      "message names the controller and the Python file and line.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ConfigError& e) {
      raise_scenario_error(e.what());
    } catch (const ControllerFailure& e) {
      PyErr_SetString(g_controller_error->ptr(), e.what());
    }
  });

  // Value types (core/types.h), with the C++ field names.
  py::class_<Pose2>(m, "Pose2", "a pose in the plane: x, y [m], theta [rad]")
      .def(py::init<>())
      .def(py::init([](double x, double y, double theta) { return Pose2{x, y, theta}; }), py::arg("x"), py::arg("y"),
           py::arg("theta") = 0.0)
      .def_readwrite("x", &Pose2::x)
      .def_readwrite("y", &Pose2::y)
      .def_readwrite("theta", &Pose2::theta)
      .def("__repr__", [](const Pose2& p) { return repr_fields<Pose2>("Pose2", {{"x", p.x}, {"y", p.y}, {"theta", p.theta}}); });
  py::class_<Twist2>(m, "Twist", "a body twist: v [m/s] along the robot's x axis, omega [rad/s]")
      .def(py::init<>())
      .def(py::init([](double v, double omega) { return Twist2{v, omega}; }), py::arg("v"), py::arg("omega"))
      .def_readwrite("v", &Twist2::v)
      .def_readwrite("omega", &Twist2::omega)
      .def("__repr__", [](const Twist2& t) { return repr_fields<Twist2>("Twist", {{"v", t.v}, {"omega", t.omega}}); });
  py::class_<WheelSpeeds>(m, "WheelSpeeds", "wheel speeds [rad/s]")
      .def(py::init<>())
      .def(py::init([](double left, double right) { return WheelSpeeds{left, right}; }), py::arg("left"), py::arg("right"))
      .def_readwrite("left", &WheelSpeeds::left)
      .def_readwrite("right", &WheelSpeeds::right)
      .def("__repr__",
           [](const WheelSpeeds& w) { return repr_fields<WheelSpeeds>("WheelSpeeds", {{"left", w.left}, {"right", w.right}}); });
  py::class_<MotorInputs>(m, "MotorInputs", "motor inputs u of the two wheels")
      .def(py::init<>())
      .def_readwrite("left", &MotorInputs::left)
      .def_readwrite("right", &MotorInputs::right)
      .def("__repr__",
           [](const MotorInputs& w) { return repr_fields<MotorInputs>("MotorInputs", {{"left", w.left}, {"right", w.right}}); });
  py::class_<WheelTorques>(m, "WheelTorques", "wheel motor torques [N m]")
      .def(py::init<>())
      .def_readwrite("left", &WheelTorques::left)
      .def_readwrite("right", &WheelTorques::right)
      .def("__repr__",
           [](const WheelTorques& w) { return repr_fields<WheelTorques>("WheelTorques", {{"left", w.left}, {"right", w.right}}); });
  py::class_<TrackingError>(m, "TrackingError", "reference - measured pose: ex, ey, norm [m], heading [rad] (world frame)")
      .def(py::init<>())
      .def_readwrite("ex", &TrackingError::ex)
      .def_readwrite("ey", &TrackingError::ey)
      .def_readwrite("norm", &TrackingError::norm)
      .def_readwrite("heading", &TrackingError::heading)
      .def("__repr__", [](const TrackingError& e) {
        return repr_fields<TrackingError>("TrackingError", {{"ex", e.ex}, {"ey", e.ey}, {"norm", e.norm}, {"heading", e.heading}});
      });
  py::class_<DiffDriveGeometry>(m, "DiffDriveGeometry", "wheel_radius_m, half_track_m (half the wheel spacing)")
      .def(py::init<>())
      .def_readwrite("wheel_radius_m", &DiffDriveGeometry::wheel_radius_m)
      .def_readwrite("half_track_m", &DiffDriveGeometry::half_track_m)
      .def("__repr__", [](const DiffDriveGeometry& g) {
        return repr_fields<DiffDriveGeometry>("DiffDriveGeometry",
                                              {{"wheel_radius_m", g.wheel_radius_m}, {"half_track_m", g.half_track_m}});
      });
  py::class_<ReferenceSample>(m, "ReferenceSample", "the reference at time t: pose and twist")
      .def(py::init<>())
      .def_readwrite("t", &ReferenceSample::t)
      .def_readwrite("pose", &ReferenceSample::pose)
      .def_readwrite("twist", &ReferenceSample::twist)
      .def("__repr__", [](const ReferenceSample& r) {
        return "trackbench.ReferenceSample(t=" + py::repr(py::float_(r.t)).cast<std::string>() +
               ", pose=" + py::repr(py::cast(r.pose)).cast<std::string>() +
               ", twist=" + py::repr(py::cast(r.twist)).cast<std::string>() + ")";
      });
  py::class_<Observation>(m, "Observation",
                          "what a controller sees at a tick: t [s], pose (measured, with the scenario's noise), "
                          "wheel_speeds [rad/s], reference (at t), preview (at t + preview_horizon_s)")
      .def(py::init<>())
      .def_readwrite("t", &Observation::t)
      .def_readwrite("pose", &Observation::pose)
      .def_readwrite("wheel_speeds", &Observation::wheel_speeds)
      .def_readwrite("reference", &Observation::reference)
      .def_readwrite("preview", &Observation::preview)
      .def("__repr__", [](const Observation& o) {
        return "trackbench.Observation(t=" + py::repr(py::float_(o.t)).cast<std::string>() +
               ", pose=" + py::repr(py::cast(o.pose)).cast<std::string>() +
               ", wheel_speeds=" + py::repr(py::cast(o.wheel_speeds)).cast<std::string>() +
               ", reference=" + py::repr(py::cast(o.reference)).cast<std::string>() + ")";
      });
  py::class_<ControllerSetup>(m, "ControllerSetup", "fixed for a run: geometry (DiffDriveGeometry), period_s [s]")
      .def(py::init<>())
      .def_readwrite("geometry", &ControllerSetup::geometry)
      .def_readwrite("period_s", &ControllerSetup::period_s)
      .def("__repr__", [](const ControllerSetup& s) {
        return "trackbench.ControllerSetup(geometry=" + py::repr(py::cast(s.geometry)).cast<std::string>() +
               ", period_s=" + py::repr(py::float_(s.period_s)).cast<std::string>() + ")";
      });
  py::class_<PlantMeasurement>(m, "PlantMeasurement", "pose (true, before sensor noise), has_pose, wheel_speeds")
      .def_readonly("pose", &PlantMeasurement::pose)
      .def_readonly("has_pose", &PlantMeasurement::has_pose)
      .def_readonly("wheel_speeds", &PlantMeasurement::wheel_speeds);
  py::class_<TickRecord>(m, "TickRecord", "everything that happened in one control tick (sim/simulation.h)")
      .def_readonly("k", &TickRecord::k)
      .def_readonly("t", &TickRecord::t)
      .def_readonly("pose", &TickRecord::pose)
      .def_readonly("has_pose", &TickRecord::has_pose)
      .def_readonly("reference", &TickRecord::reference)
      .def_readonly("twist_cmd", &TickRecord::twist_cmd)
      .def_readonly("wheels_cmd", &TickRecord::wheels_cmd)
      .def_readonly("wheels", &TickRecord::wheels)
      .def_readonly("u", &TickRecord::u)
      .def_readonly("error", &TickRecord::error)
      .def_readonly("torque", &TickRecord::torque)
      .def_readonly("speed_limited", &TickRecord::speed_limited)
      .def_readonly("torque_limited", &TickRecord::torque_limited)
      .def_readonly("link_fault", &TickRecord::link_fault)
      .def("__repr__", [](const TickRecord& r) {
        return "trackbench.TickRecord(k=" + std::to_string(r.k) + ", t=" + py::repr(py::float_(r.t)).cast<std::string>() +
               ", pose=" + py::repr(py::cast(r.pose)).cast<std::string>() + ", ...)";
      });

  // Parameter specs (core/params.h): the same specs a built-in declares.
  py::enum_<ParamType>(m, "ParamType")
      .value("number", ParamType::kNumber)
      .value("integer", ParamType::kInteger)
      .value("boolean", ParamType::kBool)
      .value("string", ParamType::kString)
      .value("number_list", ParamType::kNumberList)
      .value("number_matrix", ParamType::kNumberMatrix)
      .value("string_list", ParamType::kStringList);
  const auto default_of = [](const ParamSpec& s) -> py::object { return s.default_value ? to_python(*s.default_value) : py::none(); };
  py::class_<ParamSpec>(m, "Param",
                        "a scenario key of a controller: type, unit, default (None: required), rule and doc, "
                        "validated by the scenario loader like a built-in's (core/params.h ParamSpec)")
      .def_static(
          "number",
          [](std::string key, std::optional<double> def, std::string unit, std::string doc, std::optional<double> gt,
             std::optional<double> ge, std::optional<double> lt, std::optional<double> le, bool optional) {
            return finish(with_bounds(ParamSpec::number(std::move(key), def, std::move(unit), std::move(doc)), gt, ge, lt, le),
                          optional);
          },
          py::arg("key"), py::arg("default"), py::arg("unit") = "", py::arg("doc") = "", py::kw_only(),
          py::arg("greater_than") = py::none(), py::arg("at_least") = py::none(), py::arg("less_than") = py::none(),
          py::arg("at_most") = py::none(), py::arg("optional") = false)
      .def_static(
          "integer",
          [](std::string key, std::optional<std::int64_t> def, std::string doc, std::optional<double> gt,
             std::optional<double> ge, std::optional<double> lt, std::optional<double> le, bool optional) {
            return finish(with_bounds(ParamSpec::integer(std::move(key), def, std::move(doc)), gt, ge, lt, le), optional);
          },
          py::arg("key"), py::arg("default"), py::arg("doc") = "", py::kw_only(), py::arg("greater_than") = py::none(),
          py::arg("at_least") = py::none(), py::arg("less_than") = py::none(), py::arg("at_most") = py::none(),
          py::arg("optional") = false)
      .def_static(
          "boolean", [](std::string key, bool def, std::string doc) { return ParamSpec::boolean(std::move(key), def, std::move(doc)); },
          py::arg("key"), py::arg("default"), py::arg("doc") = "")
      .def_static(
          "string",
          [](std::string key, std::optional<std::string> def, std::string doc, std::vector<std::string> choices, bool optional) {
            ParamSpec s = ParamSpec::string(std::move(key), std::move(def), std::move(doc));
            if (!choices.empty()) (void)std::move(s).one_of(std::move(choices));  // in place
            return finish(std::move(s), optional);
          },
          py::arg("key"), py::arg("default"), py::arg("doc") = "", py::kw_only(),
          py::arg("choices") = std::vector<std::string>{}, py::arg("optional") = false)
      .def_static(
          "number_list",
          [](std::string key, std::optional<NumberList> def, std::string unit, std::string doc, int length,
             std::optional<double> gt, std::optional<double> ge, std::optional<double> lt, std::optional<double> le,
             bool optional) {
            ParamSpec s = with_bounds(ParamSpec::number_list(std::move(key), std::move(def), std::move(unit), std::move(doc)),
                                      gt, ge, lt, le);
            if (length > 0) (void)std::move(s).with_length(length);  // in place
            return finish(std::move(s), optional);
          },
          py::arg("key"), py::arg("default"), py::arg("unit") = "", py::arg("doc") = "", py::kw_only(),
          py::arg("length") = -1, py::arg("greater_than") = py::none(), py::arg("at_least") = py::none(),
          py::arg("less_than") = py::none(), py::arg("at_most") = py::none(), py::arg("optional") = false)
      .def_readonly("key", &ParamSpec::key)
      .def_readonly("type", &ParamSpec::type)
      .def_property_readonly("default", default_of)
      .def_readonly("optional", &ParamSpec::optional)
      .def_readonly("unit", &ParamSpec::unit)
      .def_readonly("doc", &ParamSpec::doc)
      .def_property_readonly("rule", &ParamSpec::rule_text)
      .def("check", [](const ParamSpec& s, const py::object& value) -> std::optional<std::string> {
            return check_value(s, from_python(value, s.type));
          }, "the loader's message for a value that breaks the rule, or None")
      .def("__repr__", [default_of](const ParamSpec& s) {
        std::string out = "trackbench.Param." + std::string(to_string(s.type)) + "('" + s.key +
                          "', default=" + py::repr(default_of(s)).cast<std::string>();
        if (!s.unit.empty()) out += ", unit='" + s.unit + "'";
        const std::string rule = s.rule_text();
        if (!rule.empty()) out += ", rule='" + rule + "'";
        return out + ")";
      });

  // Scenarios (sim/scenario.h).
  py::class_<SelectedSection>(m, "SelectedSection", "a section chosen by name from a registry: choice and params (dict)")
      .def_readonly("choice", &SelectedSection::choice)
      .def_property_readonly("params", [](const SelectedSection& s) { return to_python(s.params); })
      .def("__repr__", [](const SelectedSection& s) {
        return "trackbench.SelectedSection(choice='" + s.choice + "', params=" + py::repr(to_python(s.params)).cast<std::string>() + ")";
      });
  py::class_<Scenario>(m, "Scenario", "a loaded, validated scenario (immutable)")
      .def_readonly("name", &Scenario::name)
      .def_readonly("description", &Scenario::description)
      .def_readonly("source_path", &Scenario::source_path)
      .def_readonly("seed", &Scenario::seed)
      .def_readonly("duration_s", &Scenario::duration_s)
      .def_readonly("period_s", &Scenario::period_s)
      .def_readonly("substeps", &Scenario::substeps)
      .def_readonly("max_wheel_speed_radps", &Scenario::max_wheel_speed_radps)
      .def_readonly("initial_pose", &Scenario::initial_pose)
      .def_readonly("plugins", &Scenario::plugins)
      .def_readonly("reference", &Scenario::reference)
      .def_readonly("controller", &Scenario::controller)
      .def_readonly("inner_loop", &Scenario::inner_loop)
      .def_property_readonly("geometry", [](const Scenario& s) { return s.wheels.geometry; })
      .def_property_readonly("ticks", &Scenario::ticks)
      .def_readonly("resolved_yaml", &Scenario::resolved_yaml)
      .def("__repr__", [](const Scenario& s) {
        return "trackbench.Scenario(name='" + s.name + "', controller='" + s.controller.choice +
               "', duration_s=" + py::repr(py::float_(s.duration_s)).cast<std::string>() + ")";
      });
  m.def("load_scenario", &load_scenario_py, py::arg("path"), py::arg("overrides") = py::none(), py::arg("entry") = py::none(),
        "Loads and validates a scenario file, like `trackbench run FILE --set k=v --entry NAME`. overrides maps key "
        "paths to values ({'reference.period_s': 100}); raises ScenarioError.");
  m.def("load_scenario_text", &load_scenario_text_py, py::arg("text"), py::arg("overrides") = py::none(),
        py::arg("base_dir") = py::none(), py::arg("entry") = py::none(),
        "Loads a scenario from YAML text. Relative file names resolve against base_dir (a hidden temporary file is "
        "written there while loading), else against trackbench's data folder; messages name the text '<text>'.");
  m.def("scenario_keys_markdown", &scenario_keys_markdown, "the reference of every scenario key (trackbench keys)");
  m.def("controller_names", &controller_names, "the controller names a scenario may give, built-ins first");
  m.def(
      "controller_params",
      [](const std::string& name) {
        const ControllerEntry* e = find_controller(name);
        if (!e) throw py::key_error("no controller named '" + name + "'");
        return e->params;
      },
      py::arg("name"), "the Param specs of a controller (built-in or added)");
  m.def("load_plugin", &load_plugin, py::arg("path"), "loads a plugin file (.so or .py) once (absolute path)");
  m.def("trajectory_columns", &csv_columns, "the columns of trajectory.csv, in order");

  // Runs (sim/run.h).
  py::class_<PyRunResult>(m, "RunResult", "status, message, ticks, wall_time_s, metrics (dict), log (dict of numpy arrays)")
      .def_readonly("status", &PyRunResult::status)
      .def_readonly("message", &PyRunResult::message)
      .def_readonly("ticks", &PyRunResult::ticks)
      .def_readonly("wall_time_s", &PyRunResult::wall_time_s)
      .def_readonly("metrics", &PyRunResult::metrics)
      .def_readonly("log", &PyRunResult::log)
      .def("__repr__", [](const PyRunResult& r) {
        return "trackbench.RunResult(status='" + r.status + "', ticks=" + std::to_string(r.ticks) + ")";
      });
  m.def("run", &run_py, py::arg("scenario"), py::arg("out") = py::none(), py::kw_only(), py::arg("log") = true,
        "Runs a scenario to its end (the GIL released; Ctrl-C stops it and raises KeyboardInterrupt). With out= it "
        "writes what `trackbench run --out DIR` writes. Returns a RunResult whose log has one float64 array per "
        "trajectory.csv column (NaN where the csv is blank).");

  py::class_<PySimulation>(m, "Simulation",
                           "a run tick by tick: the simulated robot and the scenario's controller, or the given "
                           "trackbench.Controller instance")
      .def(py::init<const Scenario&, const py::object&>(), py::arg("scenario"), py::arg("controller") = py::none())
      .def("tick", &PySimulation::tick, "runs one control tick and returns its TickRecord")
      .def_property_readonly("done", &PySimulation::done)
      .def_property_readonly("time", &PySimulation::time_s, "[s] the time of the next tick")
      .def_property_readonly("ticks_done", &PySimulation::ticks_done)
      .def_property_readonly("observation", &PySimulation::observation,
                             "what the controller saw last (at reset before the first tick)")
      .def("measurement", &PySimulation::measurement,
           "the plant's measurement now: the true pose (before sensor noise) and wheel speeds")
      .def("reference_at", &PySimulation::reference_at, py::arg("t"), "the reference trajectory at time t [s]")
      .def_property_readonly("record", &PySimulation::record, "the last tick's TickRecord (None before the first)")
      .def_property_readonly("scenario", &PySimulation::scenario, py::return_value_policy::reference_internal);
}

}  // namespace trackbench::python
