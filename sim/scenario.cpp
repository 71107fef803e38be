#include "sim/scenario.h"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "controllers/controller.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace trackbench {

namespace {

// Where a value came from, so every message can name the file and line (or the --set).
struct Source {
  std::string file;
  std::map<std::string, std::string> overrides;  // key path -> "--set path=value"

  std::string where(const YAML::Node& node, const std::string& key_path) const {
    for (const auto& [path, text] : overrides) {
      if (key_path == path || key_path.rfind(path + ".", 0) == 0 || path.rfind(key_path + ".", 0) == 0)
        return text;
    }
    if (node.IsDefined() && !node.Mark().is_null()) return file + ":" + std::to_string(node.Mark().line + 1);
    return file;
  }
  [[noreturn]] void fail(const YAML::Node& node, const std::string& key_path, const std::string& what) const {
    throw ConfigError(where(node, key_path) + ": " + key_path + ": " + what);
  }
};

// n[key] without yaml-cpp's traps: const lookups of a missing key give an invalid node whose
// type queries throw. Returns an undefined node when n is not a mapping or has no such key.
YAML::Node child_of(const YAML::Node& n, const std::string& key) {
  if (n.IsDefined() && n.IsMap())
    for (const auto& kv : n)
      if (kv.first.Scalar() == key) return kv.second;
  return YAML::Node(YAML::NodeType::Undefined);
}

std::string describe(const YAML::Node& n) {
  if (n.IsNull()) return "nothing (null)";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "'" + n.Scalar() + "'";
}

bool scalar_number(const YAML::Node& n, double& out) {
  if (!n.IsScalar()) return false;
  return YAML::convert<double>::decode(n, out);
}

// Converts a YAML node to the spec's type, or returns an error text.
std::optional<ParamValue> convert(const YAML::Node& n, const ParamSpec& spec, std::string& error) {
  const std::string expected = std::string("expected a ") + to_string(spec.type) +
                               (spec.rule_text().empty() ? "" : " (" + spec.rule_text() + ")") + ", got ";
  switch (spec.type) {
    case ParamType::kNumber: {
      double v;
      if (scalar_number(n, v)) return ParamValue(v);
      break;
    }
    case ParamType::kInteger: {
      std::int64_t v;
      if (n.IsScalar() && YAML::convert<std::int64_t>::decode(n, v)) return ParamValue(v);
      break;
    }
    case ParamType::kBool: {
      bool v;
      if (n.IsScalar() && YAML::convert<bool>::decode(n, v)) return ParamValue(v);
      break;
    }
    case ParamType::kString:
      if (n.IsScalar()) return ParamValue(n.Scalar());
      break;
    case ParamType::kNumberList: {
      if (!n.IsSequence()) break;
      NumberList list;
      for (const auto& e : n) {
        double v;
        if (!scalar_number(e, v)) {
          error = expected + "an element " + describe(e);
          return std::nullopt;
        }
        list.push_back(v);
      }
      return ParamValue(list);
    }
    case ParamType::kNumberMatrix: {
      if (!n.IsSequence()) break;
      NumberMatrix m;
      for (const auto& row : n) {
        if (!row.IsSequence()) {
          error = expected + "a row " + describe(row);
          return std::nullopt;
        }
        NumberList r;
        for (const auto& e : row) {
          double v;
          if (!scalar_number(e, v)) {
            error = expected + "an element " + describe(e);
            return std::nullopt;
          }
          r.push_back(v);
        }
        m.push_back(r);
      }
      return ParamValue(m);
    }
  }
  error = expected + describe(n);
  return std::nullopt;
}

std::string known_keys(const std::vector<ParamSpec>& specs, const std::string& extra = "") {
  std::string out;
  if (!extra.empty()) out = extra;
  for (const auto& s : specs) out += (out.empty() ? "" : ", ") + s.key;
  return out;
}

// Validates the keys of one mapping against specs; `skip` is a key handled by the caller.
ParamSet load_keys(const Source& src, const YAML::Node& node, const std::string& prefix,
                   const std::vector<ParamSpec>& specs, const std::string& skip = "") {
  if (node.IsDefined() && !node.IsNull() && !node.IsMap())
    src.fail(node, prefix.empty() ? "(top level)" : prefix.substr(0, prefix.size() - 1),
             "expected a mapping of keys, got " + describe(node));
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string key = kv.first.Scalar();
      if (key == skip) continue;
      bool known = false;
      for (const auto& s : specs) known = known || s.key == key;
      if (!known) src.fail(kv.first, prefix + key, "unknown key (known: " + known_keys(specs, skip) + ")");
    }
  }
  ParamSet set;
  for (const auto& spec : specs) {
    const YAML::Node value = child_of(node, spec.key);
    const std::string path = prefix + spec.key;
    if (!value.IsDefined()) {
      if (spec.default_value) set.set(spec.key, *spec.default_value);
      else if (!spec.optional) src.fail(node, path, "required key is missing");
      continue;
    }
    std::string error;
    const auto converted = convert(value, spec, error);
    if (!converted) src.fail(value, path, error);
    if (const auto bad = check_value(spec, *converted)) src.fail(value, path, *bad);
    set.set(spec.key, *converted);
  }
  return set;
}

// Runs a section's cross-key check; its message starts with the key to blame.
void run_check(const Source& src, const YAML::Node& node, const std::string& prefix, const ParamSetCheck& check,
               const ParamSet& set) {
  if (!check) return;
  const std::string message = check(set);
  if (message.empty()) return;
  const auto colon = message.find(": ");
  const std::string key = colon == std::string::npos ? "" : message.substr(0, colon);
  const std::string what = colon == std::string::npos ? message : message.substr(colon + 2);
  // "schedule: ..." may name a key that is not written (a default): fall back to the section.
  const YAML::Node at = !key.empty() && child_of(node, key).IsDefined() ? child_of(node, key) : node;
  src.fail(at, prefix + (key.empty() ? "" : key), what);
}

std::string resolve_path(const Source& src, const YAML::Node& node, const std::string& key_path,
                         const std::string& value) {
  std::vector<fs::path> candidates;
  const fs::path p(value);
  if (p.is_absolute()) {
    candidates.push_back(p);
  } else {
    candidates.push_back(fs::absolute(fs::path(src.file).parent_path() / p));
    candidates.push_back(fs::path(data_dir()) / p);
  }
  std::error_code ec;
  for (const auto& c : candidates)
    if (fs::is_regular_file(c, ec)) return fs::weakly_canonical(c).string();
  std::string tried;
  for (const auto& c : candidates) tried += (tried.empty() ? "" : ", ") + c.lexically_normal().string();
  src.fail(node, key_path, "no such file '" + value + "' (looked for " + tried + ")");
}

YAML::Node load_yaml_file(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw ConfigError(path + ": no such file");
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot be read");
  }
}

void apply_override(YAML::Node& root, const Override& o, Source& src) {
  const std::string text = "--set " + o.path + "=" + o.value;
  YAML::Node value;
  try {
    value = YAML::Load(o.value);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(text + ": " + o.path + ": malformed YAML value: " + e.msg);
  }
  YAML::Node cur = root;
  size_t start = 0;
  while (true) {
    const size_t dot = o.path.find('.', start);
    const std::string part = o.path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw ConfigError(text + ": empty key in '" + o.path + "'");
    if (!cur.IsMap() && !cur.IsNull()) throw ConfigError(text + ": " + o.path + ": '" + part + "' is inside a value that is not a mapping");
    if (dot == std::string::npos) {
      cur[part] = value;
      break;
    }
    YAML::Node next = cur[part];
    if (!next.IsDefined() || next.IsNull()) {
      cur[part] = YAML::Node(YAML::NodeType::Map);
      next = cur[part];
    }
    cur.reset(next);
    start = dot + 1;
  }
  src.overrides[o.path] = text;
}

Eigen::MatrixXd to_matrix(const NumberMatrix& m) {
  Eigen::MatrixXd out(m.size(), m.front().size());
  for (size_t i = 0; i < m.size(); ++i)
    for (size_t j = 0; j < m[i].size(); ++j) out(i, j) = m[i][j];
  return out;
}
Eigen::MatrixXd to_column(const NumberList& v) { return Eigen::Map<const Eigen::VectorXd>(v.data(), v.size()); }
Eigen::MatrixXd to_row(const NumberList& v) { return to_column(v).transpose(); }

const std::vector<ParamSpec>& motor_file_specs() {
  static const std::vector<ParamSpec> specs = {
      ParamSpec::number_matrix("G", std::nullopt, "", "state matrix, n x n"),
      ParamSpec::number_list("H", std::nullopt, "", "input matrix, n numbers"),
      ParamSpec::number_list("C", std::nullopt, "", "output row, n numbers"),
      ParamSpec::number("D", 0.0, "", "feed-through"),
      ParamSpec::number("Ts_s", std::nullopt, "s", "sample time").greater_than(0),
  };
  return specs;
}

// Emits a validated value as YAML flow style with shortest round-trip numbers.
void emit_value(YAML::Emitter& out, const ParamValue& v) {
  if (const auto* list = std::get_if<NumberList>(&v)) {
    out << YAML::Flow << YAML::BeginSeq;
    for (double x : *list) out << format_value(x);
    out << YAML::EndSeq;
  } else if (const auto* m = std::get_if<NumberMatrix>(&v)) {
    out << YAML::Flow << YAML::BeginSeq;
    for (const auto& row : *m) {
      out << YAML::Flow << YAML::BeginSeq;
      for (double x : row) out << format_value(x);
      out << YAML::EndSeq;
    }
    out << YAML::EndSeq;
  } else if (const auto* s = std::get_if<std::string>(&v)) {
    out << YAML::DoubleQuoted << *s;
  } else {
    out << format_value(v);
  }
}

void emit_set(YAML::Emitter& out, const std::vector<ParamSpec>& specs, const ParamSet& set) {
  for (const auto& spec : specs) {
    if (!set.has(spec.key)) continue;
    out << YAML::Key << spec.key << YAML::Value;
    emit_value(out, set.values().at(spec.key));
  }
}

}  // namespace

std::int64_t Scenario::ticks() const { return std::llround(duration_s / period_s); }

std::string data_dir() {
  std::error_code ec;
  return fs::is_directory(fs::path(TRACKBENCH_DATA_DIR) / "models", ec) ? TRACKBENCH_DATA_DIR
                                                                         : TRACKBENCH_INSTALLED_DATA_DIR;
}

std::string resolve_data_path(const std::string& path) {
  std::error_code ec;
  if (fs::exists(path, ec) || fs::path(path).is_absolute()) return path;
  const fs::path in_data = fs::path(data_dir()) / path;
  return fs::exists(in_data, ec) ? in_data.string() : path;
}

Override parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set " + text + ": expected key.path=value");
  return Override{text.substr(0, eq), text.substr(eq + 1)};
}

MotorModelParams load_motor_model(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);
  const Source src{path, {}};
  const ParamSet set = load_keys(src, root, "", motor_file_specs());
  MotorModelParams m;
  m.G = to_matrix(set.number_matrix("G"));
  m.H = to_column(set.number_list("H"));
  m.C = to_row(set.number_list("C"));
  m.D = Eigen::MatrixXd::Constant(1, 1, set.number("D"));
  m.Ts_s = set.number("Ts_s");
  const std::string bad = m.check();
  if (!bad.empty()) {
    const std::string key = bad.substr(0, bad.find(':'));
    src.fail(child_of(root, key), key, bad.substr(bad.find(": ") + 2));
  }
  return m;
}

namespace {

// The keys that describe a comparison rather than one run.
bool is_compare_key(const std::string& key) { return key == "compare" || key == "paper_reference"; }

struct LoadedFile {
  YAML::Node root;
  Source src;
};

LoadedFile load_with_overrides(const std::string& path, const std::vector<Override>& overrides) {
  LoadedFile f{load_yaml_file(path), Source{path, {}}};
  if (f.root.IsNull()) f.root = YAML::Node(YAML::NodeType::Map);
  if (!f.root.IsMap()) throw ConfigError(path + ": expected a mapping of sections at the top level");
  for (const auto& o : overrides) apply_override(f.root, o, f.src);
  return f;
}

// A copy of the root without the comparison keys, sharing the value nodes (and so their marks).
YAML::Node run_part(const YAML::Node& root) {
  YAML::Node out(YAML::NodeType::Map);
  for (const auto& kv : root)
    if (!is_compare_key(kv.first.Scalar())) out[kv.first] = kv.second;
  return out;
}

Scenario load_scenario_root(const YAML::Node& root, const Source& src);

}  // namespace

Scenario load_scenario(const std::string& path, const std::vector<Override>& overrides) {
  const LoadedFile f = load_with_overrides(path, overrides);
  return load_scenario_root(run_part(f.root), f.src);
}

ComparePlan load_compare(const std::string& path, const std::vector<Override>& overrides) {
  const LoadedFile f = load_with_overrides(path, overrides);
  const Source& src = f.src;
  const YAML::Node base = run_part(f.root);
  ComparePlan plan;
  const YAML::Node list = child_of(f.root, "compare");
  if (!list.IsDefined()) {
    plan.runs.push_back(load_scenario_root(base, src));
  } else {
    if (!list.IsSequence() || list.size() == 0)
      src.fail(list, "compare", "expected a list of runs ({name: ..., controller: {...}, ...}), got " + describe(list));
    std::set<std::string> names;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const YAML::Node entry = list[i];
      const std::string where = "compare[" + std::to_string(i) + "]";
      if (!entry.IsMap()) src.fail(entry, where, "expected a mapping with a name, got " + describe(entry));
      const YAML::Node name = entry["name"];
      if (!name.IsDefined() || !name.IsScalar() || name.Scalar().empty())
        src.fail(entry, where + ".name", "each run needs a name (used as its output folder)");
      const std::string& n = name.Scalar();
      for (char c : n)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
          src.fail(name, where + ".name", "'" + n + "': use letters, digits, '_', '-' and '.' only");
      if (!names.insert(n).second) src.fail(name, where + ".name", "'" + n + "' is used twice");
      // The run is the base scenario with the entry's sections replacing the base's.
      YAML::Node merged(YAML::NodeType::Map);
      for (const auto& kv : base) merged[kv.first.Scalar()] = kv.second;
      for (const auto& kv : entry)
        if (kv.first.Scalar() != "name") merged[kv.first.Scalar()] = kv.second;
      merged["name"] = name;
      plan.runs.push_back(load_scenario_root(merged, src));
    }
  }
  const YAML::Node ref = child_of(f.root, "paper_reference");
  if (ref.IsDefined()) {
    if (!ref.IsMap()) src.fail(ref, "paper_reference", "expected {run name: {metric: value}}, got " + describe(ref));
    for (const auto& run : ref) {
      const std::string run_name = run.first.Scalar();
      bool found = false;
      for (const auto& r : plan.runs) found = found || r.name == run_name;
      if (!found) src.fail(run.first, "paper_reference." + run_name, "no run of this name in compare");
      if (!run.second.IsMap()) src.fail(run.second, "paper_reference." + run_name, "expected {metric: value}");
      for (const auto& m : run.second) {
        double v;
        const std::string key = "paper_reference." + run_name + "." + m.first.Scalar();
        if (!scalar_number(m.second, v) || !std::isfinite(v)) src.fail(m.second, key, "expected a number, got " + describe(m.second));
        plan.paper_reference[run_name].emplace_back(m.first.Scalar(), v);
      }
    }
  }
  return plan;
}

namespace {

Scenario load_scenario_root(const YAML::Node& root, const Source& src) {
  const std::string& path = src.file;
  const auto& schema = scenario_schema();
  // Unknown sections first, so a typo in a section name is not reported as "missing" elsewhere.
  std::set<std::string> known;
  for (const auto& section : schema) {
    if (section.name.empty())
      for (const auto& k : section.keys) known.insert(k.key);
    else
      known.insert(section.name);
  }
  known.insert("compare");
  known.insert("paper_reference");
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    if (!known.count(key)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      src.fail(kv.first, key, "unknown key (known: " + list + ")");
    }
  }

  Scenario sc;
  sc.source_path = path;
  // Validated sections in schema order, kept to write scenario.resolved.yaml at the end.
  struct Resolved {
    const SectionSpec* section;
    std::string choice;
    const std::vector<ParamSpec>* keys;
    ParamSet set;
  };
  std::vector<Resolved> resolved_sections;
  std::map<std::string, ParamSet> fixed;
  for (const auto& section : schema) {
    const std::string prefix = section.name.empty() ? "" : section.name + ".";
    if (section.name.empty()) {
      // Top-level keys live beside the sections: validate only those.
      YAML::Node top(YAML::NodeType::Map);
      for (const auto& kv : root)
        for (const auto& k : section.keys)
          if (kv.first.Scalar() == k.key) top[kv.first] = kv.second;
      ParamSet set = load_keys(src, top, "", section.keys);
      if (!set.has("name")) set.set("name", fs::path(path).stem().string());
      fixed[""] = set;
      continue;
    }
    const YAML::Node node = child_of(root, section.name);
    if (section.selector.empty()) {
      fixed[section.name] = load_keys(src, node, prefix, section.keys);
      run_check(src, node, prefix, section.check, fixed[section.name]);
    } else {
      std::string choice = section.default_choice;
      const YAML::Node sel = child_of(node, section.selector);
      if (node.IsDefined() && !node.IsNull() && !node.IsMap())
        src.fail(node, section.name, "expected a mapping of keys, got " + describe(node));
      if (sel.IsDefined()) {
        if (!sel.IsScalar()) src.fail(sel, prefix + section.selector, "expected a name, got " + describe(sel));
        choice = sel.Scalar();
      }
      const std::vector<ParamSpec>* keys = section.keys_for(choice);
      if (!keys) {
        std::string list;
        for (const auto& c : section.choices) list += (list.empty() ? "" : ", ") + c;
        src.fail(sel, prefix + section.selector, "unknown " + section.selector + " '" + choice + "' (known: " + list + ")");
      }
      ParamSet set = load_keys(src, node, prefix, *keys, section.selector);
      run_check(src, node, prefix, section.check_for(choice), set);
      SelectedSection picked{choice, set};
      if (section.name == "reference") sc.reference = picked;
      if (section.name == "controller") sc.controller = picked;
      if (section.name == "inner_loop") sc.inner_loop = picked;
      resolved_sections.push_back({&section, choice, keys, set});
    }
  }

  const ParamSet& top = fixed[""];
  sc.name = top.string("name");
  sc.description = top.has("description") ? top.string("description") : "";
  sc.seed = static_cast<std::uint64_t>(top.integer("seed"));
  sc.duration_s = top.number("duration_s");

  const ParamSet& control = fixed["control"];
  sc.period_s = control.number("period_s");
  sc.max_wheel_speed_radps = control.number("max_wheel_speed_radps");
  const double ticks = sc.duration_s / sc.period_s;
  if (std::abs(ticks - std::round(ticks)) > 1e-9 * std::max(1.0, ticks) || std::round(ticks) < 1)
    src.fail(child_of(root, "duration_s"), "duration_s", "must be a whole number (>= 1) of control.period_s (" +
                                                   format_value(sc.period_s) + " s)");

  // Robot: the URDF and its wheels.
  const ParamSet& robot = fixed["robot"];
  const YAML::Node robot_node = child_of(root, "robot");
  const auto robot_key = [&](const char* k) { return child_of(robot_node, k); };
  sc.urdf_path = resolve_path(src, robot_key("urdf"), "robot.urdf", robot.string("urdf"));
  sc.robot = load_urdf(sc.urdf_path);
  try {
    sc.wheels = find_wheels(sc.robot, robot.string("left_wheel_joint"), robot.string("right_wheel_joint"));
  } catch (const ConfigError& e) {
    src.fail(robot_key("left_wheel_joint").IsDefined() ? robot_key("left_wheel_joint") : robot_node,
             "robot.left_wheel_joint", e.what());
  }
  const std::string caster = robot.string("caster_link");
  if (caster != "none" && sc.robot.find_link(caster) < 0)
    src.fail(robot_key("caster_link"), "robot.caster_link", "no link named '" + caster + "' in " + sc.urdf_path);

  // Motor: the model file, then the scenario's overrides, then the whole model checked.
  const ParamSet& motor = fixed["motor"];
  const YAML::Node motor_node = child_of(root, "motor");
  const auto motor_key = [&](const std::string& k) { return child_of(motor_node, k); };
  sc.motor_model_path = resolve_path(src, motor_key("model"), "motor.model", motor.string("model"));
  sc.motor = load_motor_model(sc.motor_model_path);
  if (motor.has("G")) sc.motor.G = to_matrix(motor.number_matrix("G"));
  if (motor.has("H")) sc.motor.H = to_column(motor.number_list("H"));
  if (motor.has("C")) sc.motor.C = to_row(motor.number_list("C"));
  if (motor.has("D")) sc.motor.D = Eigen::MatrixXd::Constant(1, 1, motor.number("D"));
  if (motor.has("Ts_s")) sc.motor.Ts_s = motor.number("Ts_s");
  if (const std::string bad = sc.motor.check(); !bad.empty()) {
    const std::string key = bad.substr(0, bad.find(':'));
    src.fail(motor_key(key).IsDefined() ? motor_key(key) : motor_key("model"), "motor." + key,
             bad.substr(bad.find(": ") + 2) + " (model " + sc.motor_model_path + ")");
  }
  if (std::abs(sc.motor.Ts_s - sc.period_s) > 1e-12 * sc.period_s)
    src.fail(child_of(child_of(root, "control"), "period_s").IsDefined() ? child_of(child_of(root, "control"), "period_s") : root,
             "control.period_s",
             "must equal the motor model's sample time Ts_s = " + format_value(sc.motor.Ts_s) + " s");

  // Physics.
  const ParamSet& physics = fixed["physics"];
  sc.substeps = static_cast<int>(physics.integer("substeps"));
  sc.physics.dt_s = sc.period_s / sc.substeps;
  sc.physics.gravity_mps2 = physics.number("gravity_mps2");
  sc.physics.solver_iterations = static_cast<int>(physics.integer("solver_iterations"));
  sc.physics.ground_friction = physics.number("ground_friction");
  sc.physics.wheel_friction = physics.number("wheel_friction");
  sc.physics.caster_friction = physics.number("caster_friction");
  sc.physics.body_friction = physics.number("body_friction");
  sc.physics.wheel_sphere_collision = physics.string("wheel_collision") == "sphere";
  sc.physics.max_wheel_torque_Nm = motor.number("max_torque_Nm");
  sc.physics.caster_link = caster == "none" ? "" : caster;

  // Model-based designs (the LQR gains) are solved here, once, so that an impossible design is a
  // load error with the section's line rather than a failure mid-run.
  const auto try_build = [&](const char* section, const std::function<void()>& build) {
    try {
      build();
    } catch (const std::exception& e) {
      const YAML::Node at = child_of(root, section).IsDefined() ? child_of(root, section) : root;
      src.fail(at, section, std::string("cannot be built: ") + e.what());
    }
  };
  try_build("controller", [&] {
    find_controller(sc.controller.choice)->create(sc.controller.params, ControllerSetup{sc.wheels.geometry, sc.period_s});
  });
  try_build("inner_loop", [&] {
    find_wheel_loop(sc.inner_loop.choice)->create(sc.inner_loop.params, WheelLoopSetup{sc.motor, sc.period_s});
  });

  const ParamSet& pose = fixed["initial_pose"];
  sc.initial_pose = Pose2{pose.number("x"), pose.number("y"), pose.number("theta")};
  const ParamSet& noise = fixed["noise"];
  sc.noise = SensorNoise{noise.number("pose_xy_std_m"), noise.number("pose_theta_std_rad"),
                         noise.number("wheel_speed_std_radps")};
  const ParamSet& disturbance = fixed["disturbance"];
  sc.push.start_s = disturbance.number("push_start_s");
  sc.push.duration_s = disturbance.number("push_duration_s");
  sc.push.fx_N = disturbance.number_list("push_force_N")[0];
  sc.push.fy_N = disturbance.number_list("push_force_N")[1];
  sc.write_trajectory = fixed["output"].boolean("trajectory");
  sc.render = fixed["render"];
  sc.hil = fixed["hil"];

  // scenario.resolved.yaml: every key, defaults filled in, file paths absolute and the motor
  // model written out in full, so the run repeats exactly even if a model file changes.
  fixed["robot"].set("urdf", sc.urdf_path);
  fixed["motor"].set("model", sc.motor_model_path);
  {
    NumberMatrix G(sc.motor.G.rows(), NumberList(sc.motor.G.cols()));
    for (int i = 0; i < sc.motor.G.rows(); ++i)
      for (int j = 0; j < sc.motor.G.cols(); ++j) G[i][j] = sc.motor.G(i, j);
    fixed["motor"].set("G", G);
    fixed["motor"].set("H", NumberList(sc.motor.H.data(), sc.motor.H.data() + sc.motor.H.size()));
    NumberList C(sc.motor.C.cols());
    for (int j = 0; j < sc.motor.C.cols(); ++j) C[j] = sc.motor.C(0, j);
    fixed["motor"].set("C", C);
    fixed["motor"].set("D", sc.motor.D(0, 0));
    fixed["motor"].set("Ts_s", sc.motor.Ts_s);
  }
  YAML::Emitter out;
  out << YAML::BeginMap;
  for (const auto& section : schema) {
    if (section.name.empty()) {
      emit_set(out, section.keys, fixed[""]);
      continue;
    }
    out << YAML::Key << section.name << YAML::Value << YAML::BeginMap;
    if (section.selector.empty()) {
      emit_set(out, section.keys, fixed[section.name]);
    } else {
      for (const auto& r : resolved_sections) {
        if (r.section != &section) continue;
        out << YAML::Key << section.selector << YAML::Value << YAML::DoubleQuoted << r.choice;
        emit_set(out, *r.keys, r.set);
      }
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  sc.resolved_yaml = std::string(out.c_str()) + "\n";
  return sc;
}

}  // namespace

}  // namespace trackbench
