#include "sim/scenario.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <cctype>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "controllers/controller.h"
#include "core/error.h"
#include "core/input_file.h"
#include "plugins/loader.h"
#include "sim/control_period.h"
#include "sim/scenario_sections.h"
#include "sim/scenario_source.h"

namespace fs = std::filesystem;

namespace trackbench {

namespace {

// A run's name is its output folder: letters, digits, '_', '-' and '.' only, and not "." or "..".
bool folder_name_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'; }

// What is wrong with `name` as a folder name ("" when nothing is); `why` follows the rule's text.
std::string folder_name_problem(const std::string& name, const std::string& why = "") {
  for (char c : name)
    if (!folder_name_char(c)) return "'" + ConfigError::one_line(name) + "': use letters, digits, '_', '-' and '.' only" + why;
  if (name.empty() || name == "." || name == "..") return "'" + name + "' is not a folder name";
  if (name.size() > 255)  // NAME_MAX of Linux file systems: found here, not after other runs wrote
    return "'" + name.substr(0, 24) + "...' is " + std::to_string(name.size()) + " bytes; a folder name holds at most 255";
  return "";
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
      if (n.IsScalar() && !quoted(n) && YAML::convert<std::int64_t>::decode(n, v)) return ParamValue(v);
      break;
    }
    case ParamType::kBool: {
      bool v;
      if (n.IsScalar() && !quoted(n) && YAML::convert<bool>::decode(n, v)) return ParamValue(v);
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
    case ParamType::kStringList: {
      // One name alone may be given without brackets (`package_path: ws`, `--set ...=ws`).
      if (n.IsScalar() && !n.Scalar().empty()) return ParamValue(StringList{n.Scalar()});
      if (!n.IsSequence()) break;
      StringList names;
      for (const auto& e : n) {
        if (!e.IsScalar()) {
          error = expected + "an element " + describe(e);
          return std::nullopt;
        }
        names.push_back(e.Scalar());
      }
      return ParamValue(names);
    }
  }
  error = expected + describe(n);
  return std::nullopt;
}

std::string known_keys(const std::vector<ParamSpec>& specs, const std::vector<std::string>& extra = {}) {
  std::string out;
  for (const auto& e : extra) out += (out.empty() ? "" : ", ") + e;
  for (const auto& s : specs) out += (out.empty() ? "" : ", ") + s.key;
  return out;
}

// Validates the keys of one mapping against specs; `skip` are keys handled by the caller.
ParamSet load_keys(const Source& src, const YAML::Node& node, const std::string& prefix,
                   const std::vector<ParamSpec>& specs, const std::vector<std::string>& skip = {}) {
  if (node.IsDefined() && !node.IsNull() && !node.IsMap())
    src.fail(node, prefix.empty() ? "(top level)" : prefix.substr(0, prefix.size() - 1),
             "expected a mapping of keys, got " + describe(node));
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string key = kv.first.Scalar();
      if (std::find(skip.begin(), skip.end(), key) != skip.end()) continue;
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

// A list of mappings (ListSpec): each item's keys validated like a section's, named KEY[i].key in
// messages; an empty list when the key is left out or null.
std::vector<ParamSet> load_list(const Source& src, const YAML::Node& section_node, const std::string& prefix,
                                const ListSpec& list) {
  const YAML::Node node = child_of(section_node, list.key);
  const std::string path = prefix + list.key;
  std::vector<ParamSet> items;
  if (!node.IsDefined() || node.IsNull()) return items;
  const std::string keys = "{" + known_keys(list.item_keys) + "}";
  if (!node.IsSequence()) src.fail(node, path, "expected a list of mappings " + keys + ", got " + describe(node));
  if (node.size() > list.max_items)
    src.fail(node, path, "expected at most " + std::to_string(list.max_items) + " items, got " + std::to_string(node.size()));
  for (std::size_t i = 0; i < node.size(); ++i) {
    const YAML::Node item = node[i];
    const std::string item_path = path + "[" + std::to_string(i) + "]";
    if (!item.IsMap()) src.fail(item, item_path, "expected a mapping " + keys + ", got " + describe(item));
    items.push_back(load_keys(src, item, item_path + ".", list.item_keys));
  }
  return items;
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

// yaml-cpp keeps the first of two equal keys and drops the second without a word: refuse them.
void refuse_duplicate_keys(const std::string& path, const YAML::Node& n, const std::string& prefix) {
  if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i) refuse_duplicate_keys(path, n[i], prefix + "[" + std::to_string(i) + "]");
    return;
  }
  if (!n.IsMap()) return;
  std::map<std::string, int> seen;  // key -> line
  for (const auto& kv : n) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "?";
    const std::string key_path = prefix.empty() ? key : prefix + "." + key;
    const int line = kv.first.Mark().line + 1;
    const auto [at, fresh] = seen.emplace(key, line);
    if (!fresh)
      throw ConfigError(path + ":" + std::to_string(line) + ": " + key_path + ": given twice (also at line " +
                        std::to_string(at->second) + ")");
    refuse_duplicate_keys(path, kv.second, key_path);
  }
}

// Counts the nodes of a YAML text as the parser meets them, and stops at the limit: yaml-cpp's
// nodes cost about a kilobyte each and a mapping takes time quadratic in its keys, so counting
// before building them keeps a file of many small keys from taking minutes and gigabytes.
class NodeCounter : public YAML::EventHandler {
 public:
  struct TooMany {
    YAML::Mark mark;
  };
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { count(mark); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { count(mark); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t, const std::string&) override { count(mark); }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    count(mark);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    count(mark);
  }
  void OnMapEnd() override {}

 private:
  void count(const YAML::Mark& mark) {
    if (++nodes_ > kMaxYamlNodes) throw TooMany{mark};
  }
  std::size_t nodes_ = 0;
};

// Builds nothing: lets a YAML::Parser run over a text to see where its documents start.
struct DocumentStarts : YAML::EventHandler {
  std::vector<YAML::Mark> marks;  // the last two
  void OnDocumentStart(const YAML::Mark& mark) override {
    if (marks.size() == 2) marks.erase(marks.begin());
    marks.push_back(mark);
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// yaml-cpp 0.7's LoadAll never returns on a ',' at the top level of a sequence or of the
// document ("," alone, "- 1\n, 2"): the parser reports a document without consuming the ',', and
// LoadAll collects empty documents until memory runs out (found by fuzz/scenario_set and
// fuzz/scenario_yaml). Returns the 1-based line of such a ',' (0: none) before LoadAll sees it.
// Parse errors are left to LoadAll, which reports them the same way.
int stalled_document_line(std::istream& in) {
  YAML::Parser parser(in);
  DocumentStarts starts;
  try {
    while (parser.HandleNextDocument(starts))
      if (starts.marks.size() == 2 && starts.marks[0].pos == starts.marks[1].pos) return starts.marks[1].line + 1;
  } catch (const YAML::Exception&) {
  }
  return 0;
}

void refuse_too_many_nodes(const std::string& path, const std::string& text) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  NodeCounter counter;
  try {
    while (parser.HandleNextDocument(counter)) {
    }
  } catch (const NodeCounter::TooMany& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": more than " + std::to_string(kMaxYamlNodes) +
                      " YAML nodes (keys, values and lists; a scenario has a few hundred; docs/outputs.md, Limits)");
  }
}

}  // namespace

std::string read_yaml_text(const std::string& path) {
  std::string text = read_input_file(path, kMaxYamlFileBytes, "a scenario or motor model file");
  {
    std::istringstream in(text);
    if (const int line = stalled_document_line(in))
      throw ConfigError(path + ":" + std::to_string(line) + ": malformed YAML: a ',' outside any [...] or {...}");
  }
  try {
    refuse_too_many_nodes(path, text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  return text;
}

namespace {

YAML::Node load_yaml_file(const std::string& path) {
  const std::string text = read_yaml_text(path);
  try {
    const std::vector<YAML::Node> docs = YAML::LoadAll(text);
    if (docs.size() > 1)
      throw ConfigError(path + ":" + std::to_string(docs[1].Mark().line + 1) +
                        ": a second YAML document (after ---) would be ignored: one scenario or model per file");
    // A file of comments only (or empty, or cut short before its first key) has no document: a
    // null node that carries a mark (line 1), so "required key is missing" still says FILE:1.
    const YAML::Node root = docs.empty() ? YAML::Load("~") : docs.front();
    refuse_duplicate_keys(path, root, "");
    return root;
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
}

// A copy of `node` with `value` at parts[i..]: only the mappings along the path are copied, so
// the file's nodes (shared by every run of a comparison) are never changed and keep their marks.
YAML::Node with_value_at(const YAML::Node& node, const std::vector<std::string>& parts, std::size_t i,
                         const YAML::Node& value, const std::string& text, const std::string& path) {
  if (node.IsDefined() && !node.IsNull() && !node.IsMap())
    throw ConfigError(text + ": " + path + ": '" + parts[i] + "' is inside a value that is not a mapping");
  YAML::Node copy(YAML::NodeType::Map);
  if (node.IsDefined() && node.IsMap())
    for (const auto& kv : node) copy[kv.first] = kv.second;
  if (i + 1 == parts.size()) {
    copy[parts[i]] = value;
  } else {
    copy[parts[i]] = with_value_at(child_of(node, parts[i]), parts, i + 1, value, text, path);
  }
  return copy;
}

std::vector<std::string> split_path(const std::string& path, const std::string& text) {
  std::vector<std::string> parts;
  for (std::size_t start = 0;;) {
    const std::size_t dot = path.find('.', start);
    parts.push_back(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (parts.back().empty()) throw ConfigError(text + ": empty key in '" + path + "'");
    if (dot == std::string::npos) return parts;
    start = dot + 1;
  }
}

// Returns root with the override applied; `path` is the key path inside root (the override's own
// path, or what follows the run name of an override addressed to one compare run).
YAML::Node apply_override(const YAML::Node& root, const std::string& path, const Override& o, Source& src) {
  const std::string text = o.label.empty() ? "--set " + o.path + "=" + o.value : o.label;
  YAML::Node value;
  try {
    std::istringstream in(o.value);
    if (stalled_document_line(in))
      throw ConfigError(text + ": " + o.path + ": malformed YAML value: a ',' outside any [...] or {...}");
    const std::vector<YAML::Node> docs = YAML::LoadAll(o.value);
    if (docs.size() > 1) throw ConfigError(text + ": " + o.path + ": a value must be one YAML document");
    value = docs.empty() ? YAML::Node(YAML::NodeType::Null) : docs.front();
  } catch (const YAML::ParserException& e) {
    throw ConfigError(text + ": " + o.path + ": malformed YAML value: " + e.msg);
  }
  const YAML::Node out = with_value_at(root, split_path(path, text), 0, value, text, path);
  src.overrides[path] = text;
  return out;
}

Eigen::MatrixXd to_matrix(const NumberMatrix& m) {
  Eigen::MatrixXd out(m.size(), m.front().size());
  for (size_t i = 0; i < m.size(); ++i)
    for (size_t j = 0; j < m[i].size(); ++j) out(i, j) = m[i][j];
  return out;
}
Eigen::MatrixXd to_column(const NumberList& v) { return Eigen::Map<const Eigen::VectorXd>(v.data(), v.size()); }
Eigen::MatrixXd to_row(const NumberList& v) { return to_column(v).transpose(); }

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
  } else if (const auto* names = std::get_if<StringList>(&v)) {
    out << YAML::Flow << YAML::BeginSeq;
    for (const auto& name : *names) out << YAML::DoubleQuoted << name;
    out << YAML::EndSeq;
  } else if (const auto* s = std::get_if<std::string>(&v)) {
    out << YAML::DoubleQuoted << *s;
  } else {
    out << format_value(v);
  }
}

// `notes`: a comment after a key, by its full name ("motor.max_torque_Nm").
void emit_set(YAML::Emitter& out, const std::vector<ParamSpec>& specs, const ParamSet& set,
              const std::string& prefix = "", const std::map<std::string, std::string>& notes = {}) {
  for (const auto& spec : specs) {
    if (!set.has(spec.key)) continue;
    out << YAML::Key << spec.key << YAML::Value;
    emit_value(out, set.values().at(spec.key));
    if (const auto note = notes.find(prefix + spec.key); note != notes.end()) out << YAML::Comment(note->second);
  }
}

}  // namespace

const RobotModel& plant_robot(const Scenario& sc) { return sc.plant.robot.links.empty() ? sc.robot : sc.plant.robot; }
const WheelJoints& plant_wheels(const Scenario& sc) {
  return sc.plant.robot.links.empty() ? sc.wheels : sc.plant.wheels;
}
const MotorModelParams& plant_left_motor(const Scenario& sc) {
  return sc.plant.left_motor.G.size() == 0 ? sc.motor : sc.plant.left_motor;
}
const MotorModelParams& plant_right_motor(const Scenario& sc) {
  return sc.plant.right_motor.G.size() == 0 ? sc.motor : sc.plant.right_motor;
}

std::int64_t Scenario::ticks() const { return std::llround(duration_s / period_s); }

Override parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set " + text + ": expected key.path=value");
  return Override{text.substr(0, eq), text.substr(eq + 1)};
}

MotorModelDescription load_motor_description(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);
  const Source src{path, {}};
  // `form:` picks the other keys (core/motor_model.h); a file without it is discrete, as
  // models/motor_paper.yaml.
  const YAML::Node form_node = child_of(root, "form");
  MotorForm form = MotorForm::kDiscrete;
  if (form_node.IsDefined()) {
    const auto& names = motor_form_names();
    const std::string text = form_node.IsScalar() ? form_node.Scalar() : "";
    const auto it = std::find(names.begin(), names.end(), text);
    if (it == names.end()) {
      std::string known;
      for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
      src.fail(form_node, "form", "expected one of: " + known + ", got " + describe(form_node));
    }
    form = static_cast<MotorForm>(it - names.begin());
  }
  const ParamSet set = load_keys(src, root, "", motor_form_specs(form), {"form"});
  try {
    return describe_motor(form, set);
  } catch (const std::invalid_argument& e) {
    const std::string bad = e.what();
    const std::string key = bad.substr(0, bad.find(':'));
    src.fail(child_of(root, key).IsDefined() ? child_of(root, key) : root, key, bad.substr(bad.find(": ") + 2));
  }
}

MotorModelParams load_motor_model(const std::string& path, double period_s) {
  const MotorModelDescription m = load_motor_description(path);
  if (m.form == MotorForm::kDiscrete && period_s <= 0.0) return m.discrete;
  const double at = period_s > 0.0 ? period_s : 0.01;
  try {
    return motor_model_at(m, at);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(path + ": cannot convert the model to a sample time of " + format_value(at) + " s: " + e.what());
  }
}

namespace {

// The keys that describe a comparison or an experiment (experiments/) rather than one run.
bool is_compare_key(const std::string& key) {
  return key == "compare" || key == "paper_reference" || key == "experiment";
}

// A copy of the root without the comparison keys, sharing the value nodes (and so their marks).
YAML::Node run_part(const YAML::Node& root) {
  YAML::Node out(YAML::NodeType::Map);
  for (const auto& kv : root)
    if (!is_compare_key(kv.first.Scalar())) out[kv.first] = kv.second;
  return out;
}

// The top-level keys of one run: the schema's sections and its top-level keys.
const std::set<std::string>& run_keys() {
  static const std::set<std::string> keys = [] {
    std::set<std::string> out;
    for (const auto& section : scenario_schema()) {
      if (!section.name.empty()) out.insert(section.name);
      else
        for (const auto& k : section.keys) out.insert(k.key);
    }
    out.insert("plugins");
    return out;
  }();
  return keys;
}

std::string first_part(const std::string& path) { return path.substr(0, path.find('.')); }

std::string override_text(const Override& o) { return o.label.empty() ? "--set " + o.path + "=" + o.value : o.label; }

// A scenario file read for running: the comparison's own keys (`compare:`, `paper_reference:`)
// have their overrides applied; every other override is kept for the runs, with the run it is
// addressed to: "" for every run, or a compare entry's name (`--set polar.controller.k_rho=0.3`).
struct ScenarioFile {
  YAML::Node root;
  Source src;
  YAML::Node list;                  // the compare: list, undefined when the file has none
  YAML::Node list_key;              // its key, for messages about the list as a whole
  std::vector<std::string> names;   // the compare entries' names
  struct RunOverride {
    std::size_t index;  // into the overrides as given
    std::string run;    // "" for every run
    std::string path;   // the key path inside the run
  };
  std::vector<RunOverride> run_overrides;
};

Scenario load_scenario_root(const YAML::Node& root, const Source& src);

ScenarioFile read_scenario_file(const std::string& path, const std::vector<Override>& overrides) {
  ScenarioFile f{load_yaml_file(path), Source{path, {}}, {}, {}, {}, {}};
  if (f.root.IsNull()) f.root = YAML::Node(YAML::NodeType::Map);
  if (!f.root.IsMap())
    f.src.fail(f.root, "(top level)", "expected a mapping of sections (duration_s: ..., controller: {...}), got " +
                                          describe(f.root));
  for (const auto& o : overrides)
    if (is_compare_key(first_part(o.path))) f.root = apply_override(f.root, o.path, o, f.src);
  const Source& src = f.src;

  f.list = child_of(f.root, "compare");
  for (const auto& kv : f.root)
    if (kv.first.Scalar() == "compare") f.list_key = kv.first;
  if (f.list.IsDefined()) {
    if (!f.list.IsSequence() || f.list.size() == 0)
      src.fail(f.list, "compare", "expected a list of runs ({name: ..., controller: {...}, ...}), got " + describe(f.list));
    for (std::size_t i = 0; i < f.list.size(); ++i) {
      const YAML::Node entry = f.list[i];
      const std::string where = "compare[" + std::to_string(i) + "]";
      if (!entry.IsMap()) src.fail(entry, where, "expected a mapping with a name, got " + describe(entry));
      const YAML::Node name = child_of(entry, "name");
      if (!name.IsDefined() || !name.IsScalar() || name.Scalar().empty())
        src.fail(entry, where + ".name", "each run needs a name (used as its output folder)");
      const std::string& n = name.Scalar();
      if (const std::string bad = folder_name_problem(n); !bad.empty()) src.fail(name, where + ".name", bad);
      // `--set NAME.key=value` addresses one run: a run named like a scenario key would be ambiguous.
      if (run_keys().count(n) || is_compare_key(n))
        src.fail(name, where + ".name", "'" + n + "' is a scenario key; give the run another name");
      for (const auto& other : f.names)
        if (other == n) src.fail(name, where + ".name", "'" + n + "' is used twice");
      f.names.push_back(n);
    }
  }

  for (std::size_t i = 0; i < overrides.size(); ++i) {
    const Override& o = overrides[i];
    const std::string head = first_part(o.path);
    if (is_compare_key(head)) continue;
    if (run_keys().count(head) || f.names.empty()) {
      if (head == "name" && !f.names.empty())
        throw ConfigError(override_text(o) + ": name: each run of a comparison is named by its compare entry");
      f.run_overrides.push_back({i, "", o.path});
      continue;
    }
    // Addressed to one run: the longest entry name that prefixes the path (names may hold dots).
    std::string run;
    for (const auto& n : f.names)
      if (o.path.size() > n.size() + 1 && o.path.compare(0, n.size() + 1, n + ".") == 0 && n.size() > run.size())
        run = n;
    if (run.empty()) {
      std::string runs;
      for (const auto& n : f.names) runs += (runs.empty() ? "" : ", ") + n;
      throw ConfigError(override_text(o) + ": " + head + ": neither a scenario key nor a run of this comparison (runs: " +
                        runs + ")");
    }
    const std::string inner = o.path.substr(run.size() + 1);
    if (first_part(inner) == "name")
      throw ConfigError(override_text(o) + ": name: each run of a comparison is named by its compare entry");
    f.run_overrides.push_back({i, run, inner});
  }
  return f;
}

// One run of a scenario file: compare entry `index` (the base with the entry's sections replacing
// the base's), or the file's one run when it has no compare: list (index 0); then the overrides
// that reach it, applied after the entry's sections so that they are what the run runs with.
Scenario load_run(const ScenarioFile& f, std::size_t index, const std::vector<Override>& overrides,
                  std::vector<std::size_t>* applied) {
  Source src = f.src;
  YAML::Node root = run_part(f.root);
  std::string run_name;
  if (f.list.IsDefined()) {
    const YAML::Node entry = f.list[index];
    // The base's keys that the entry does not give, then the entry's own (key nodes kept, so
    // that messages keep their lines; yaml-cpp compares node keys by identity, not by text).
    YAML::Node merged(YAML::NodeType::Map);
    for (const auto& kv : root)
      if (kv.first.Scalar() != "name" && !child_of(entry, kv.first.Scalar()).IsDefined()) merged[kv.first] = kv.second;
    for (const auto& kv : entry) merged[kv.first] = kv.second;
    root = merged;
    run_name = f.names[index];
  }
  for (const auto& ro : f.run_overrides) {
    if (!ro.run.empty() && ro.run != run_name) continue;
    root = apply_override(root, ro.path, overrides[ro.index], src);
    if (applied) applied->push_back(ro.index);
  }
  if (run_name.empty()) return load_scenario_root(root, src);
  try {
    return load_scenario_root(root, src);
  } catch (const ConfigError& e) {
    // Say which run failed; for an override given to every run, say how to give it to some only.
    std::string message = std::string(e.what()) + " (in compare run '" + run_name + "'";
    for (const auto& ro : f.run_overrides) {
      const std::string text = override_text(overrides[ro.index]);
      if (!ro.run.empty() || f.names.size() < 2 || std::string(e.what()).rfind(text + ":", 0) != 0) continue;
      const std::string& other = f.names[index == 0 ? 1 : 0];
      message += "; to set it on some runs only, address them by name: --set " + other + "." +
                 overrides[ro.index].path + "=" + overrides[ro.index].value;
      break;
    }
    throw ConfigError(message + ")");
  }
}

std::string names_list(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

Scenario load_scenario(const std::string& path, const std::vector<Override>& overrides, const std::string& entry) {
  const ScenarioFile f = read_scenario_file(path, overrides);
  if (entry.empty()) {
    if (f.list.IsDefined())
      f.src.fail(f.list_key, "compare",
                 "this file compares " + std::to_string(f.names.size()) + " runs (" + names_list(f.names) +
                     "): run them with `trackbench compare " + path + "`, or one of them with `--entry NAME`");
    return load_run(f, 0, overrides, nullptr);
  }
  if (!f.list.IsDefined()) throw ConfigError("--entry " + entry + ": " + path + " has no compare: list");
  for (std::size_t i = 0; i < f.names.size(); ++i)
    if (f.names[i] == entry) return load_run(f, i, overrides, nullptr);
  f.src.fail(f.list_key, "compare", "--entry " + entry + ": no run of this name (runs: " + names_list(f.names) + ")");
}

ComparePlan load_compare(const std::string& path, const std::vector<Override>& overrides) {
  const ScenarioFile f = read_scenario_file(path, overrides);
  const Source& src = f.src;
  ComparePlan plan;
  for (auto [key, field] : {std::pair{"name", &plan.name}, std::pair{"description", &plan.description}})
    if (const YAML::Node n = child_of(f.root, key); n && n.IsScalar()) *field = n.Scalar();
  const std::size_t n_runs = f.list.IsDefined() ? f.names.size() : 1;
  for (std::size_t i = 0; i < n_runs; ++i) {
    plan.applied_overrides.emplace_back();
    plan.runs.push_back(load_run(f, i, overrides, &plan.applied_overrides.back()));
  }
  std::vector<std::string> run_names;
  for (const auto& r : plan.runs) run_names.push_back(r.name);
  plan.paper_reference = load_paper_reference(child_of(f.root, "paper_reference"), run_names, src);
  // The paper's figures belong to the paper's setup: a run that an override changed is compared
  // with the same run loaded as the file has it.
  if (!plan.paper_reference.empty() && !overrides.empty()) {
    const ScenarioFile as_written = read_scenario_file(path, {});
    for (std::size_t i = 0; i < n_runs; ++i) {
      if (!plan.paper_reference.count(plan.runs[i].name)) continue;
      std::vector<std::string> d;
      try {
        d = setup_differences(plan.runs[i].resolved_yaml, load_run(as_written, i, {}, nullptr).resolved_yaml);
      } catch (const ConfigError& e) {
        d = {std::string("the file does not load without the overrides (") + e.what() + ")"};
      }
      if (!d.empty()) plan.paper_setup_differences[plan.runs[i].name] = std::move(d);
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
  known.insert("experiment");
  known.insert("plugins");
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
  // Plugins first: they add the controllers and inner loops that the sections below may name.
  const YAML::Node plugins = child_of(root, "plugins");
  if (plugins.IsDefined() && !plugins.IsNull()) {
    if (!plugins.IsSequence())
      src.fail(plugins, "plugins", "expected a list of plugin files (.so or .py), got " + describe(plugins));
    for (std::size_t i = 0; i < plugins.size(); ++i) {
      const YAML::Node p = plugins[i];
      const std::string key = "plugins[" + std::to_string(i) + "]";
      if (!p.IsScalar() || p.Scalar().empty()) src.fail(p, key, "expected a file name, got " + describe(p));
      // Files named in the scenario are relative to it; in --set, to where the command runs.
      const bool from_command_line = src.overrides.count("plugins") != 0;
      std::error_code ec;
      const fs::path given(p.Scalar());
      const std::string file = from_command_line && given.is_relative() && fs::is_regular_file(given, ec)
                                   ? fs::weakly_canonical(fs::absolute(given)).string()
                                   : resolve_path(src, p, key, p.Scalar());
      try {
        load_plugin(file);
      } catch (const InstallError&) {
        throw;  // the Python package is missing: the installation's fault, not this key's
      } catch (const std::exception& e) {
        src.fail(p, key, e.what());
      }
      sc.plugins.push_back(file);
    }
  }
  // Validated sections in schema order, kept to write scenario.resolved.yaml at the end.
  struct Resolved {
    const SectionSpec* section;
    std::string choice;
    const std::vector<ParamSpec>* keys;
    ParamSet set;
  };
  std::vector<Resolved> resolved_sections;
  std::map<std::string, ParamSet> fixed;
  std::map<std::string, std::vector<ParamSet>> fixed_lists;  // by full key, "ground.boxes"
  for (const auto& section : schema) {
    const std::string prefix = section.name.empty() ? "" : section.name + ".";
    if (section.name.empty()) {
      // Top-level keys live beside the sections: validate only those.
      YAML::Node top(YAML::NodeType::Map);
      for (const auto& kv : root)
        for (const auto& k : section.keys)
          if (kv.first.Scalar() == k.key) top[kv.first] = kv.second;
      ParamSet set = load_keys(src, top, "", section.keys);
      if (!set.has("name")) {
        // The file's name, made a safe folder name.
        std::string stem = fs::path(path).stem().string();
        for (char& c : stem)
          if (!folder_name_char(c)) c = '_';
        set.set("name", stem == "." || stem == ".." || stem.empty() ? std::string("scenario") : stem);
      } else {
        // The name is the output folder under runs/: the same rule as a compare entry's name.
        const std::string bad = folder_name_problem(set.string("name"), " (it names the output folder)");
        if (!bad.empty()) src.fail(child_of(root, "name"), "name", bad);
      }
      fixed[""] = set;
      continue;
    }
    const YAML::Node node = child_of(root, section.name);
    if (section.selector.empty()) {
      std::vector<std::string> list_keys;
      for (const auto& list : section.lists) list_keys.push_back(list.key);
      fixed[section.name] = load_keys(src, node, prefix, section.keys, list_keys);
      for (const auto& list : section.lists) fixed_lists[prefix + list.key] = load_list(src, node, prefix, list);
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
        // Controllers and inner loops may also come from plugins: list what this process has.
        const std::vector<std::string> names = section.name == "controller"   ? controller_names()
                                               : section.name == "inner_loop" ? wheel_loop_names()
                                                                              : section.choices;
        std::string list;
        for (const auto& c : names) list += (list.empty() ? "" : ", ") + c;
        src.fail(sel, prefix + section.selector, "unknown " + section.selector + " '" + choice + "' (known: " + list + ")");
      }
      const std::string origin = section.name == "controller"   ? find_controller(choice)->origin
                                 : section.name == "inner_loop" ? find_wheel_loop(choice)->origin
                                                                : std::string();
      if (!origin.empty() && origin[0] != '<' && std::find(sc.plugins.begin(), sc.plugins.end(), origin) == sc.plugins.end())
        src.fail(sel, prefix + section.selector, "'" + choice + "' comes from the plugin " + origin +
                                                     ", which this scenario does not list under plugins:");
      // `--set inner_loop.name=none` keeps the file's other keys of the section, written for the
      // file's choice: say so, and how to replace the section instead.
      const auto selector_set = src.overrides.find(prefix + section.selector);
      if (selector_set != src.overrides.end() && node.IsMap())
        for (const auto& kv : node) {
          const std::string key = kv.first.Scalar();
          bool is_key = key == section.selector;
          for (const auto& spec : *keys) is_key = is_key || spec.key == key;
          if (is_key) continue;
          const std::string line = kv.first.Mark().is_null() ? "" : ":" + std::to_string(kv.first.Mark().line + 1);
          throw ConfigError(selector_set->second + ": " + prefix + key + ": not a key of " + section.name + " '" +
                            choice + "' (" + (keys->empty() ? std::string("it has no other keys") : "known: " + known_keys(*keys)) +
                            "); it is the file's (" + path + line +
                            "): to replace the whole section, --set '" + section.name + "={" + section.selector +
                            ": " + choice + "}'");
        }
      ParamSet set = load_keys(src, node, prefix, *keys, {section.selector});
      if (section.name == "reference" && choice == "route") read_route_file(src, node, set);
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

  load_control_section(fixed["control"], root, src, sc);  // the period and the step deadline

  // scenario.resolved.yaml's notes after keys whose value came from elsewhere (the URDF).
  std::map<std::string, std::string> resolved_notes;

  // Robot: the URDF, its wheels and casters (sim/robot_section.cpp).
  load_robot_section(fixed["robot"], root, src, sc, resolved_notes);

  // Motor: the model file, then the scenario's overrides, then the whole model checked.
  const ParamSet& motor = fixed["motor"];
  const YAML::Node motor_node = child_of(root, "motor");
  const auto motor_key = [&](const std::string& k) { return child_of(motor_node, k); };
  sc.motor_model_path = resolve_path(src, motor_key("model"), "motor.model", motor.string("model"));
  // Any form of model file (core/motor_model.h) becomes a discrete model: at its own sample time
  // for a discrete file, at the control period for the others. The keys below override that
  // model, and it is then converted to the control period if its Ts_s differs.
  const MotorModelDescription described = load_motor_description(sc.motor_model_path);
  if (described.form == MotorForm::kDiscrete) {
    sc.motor = described.discrete;
  } else {
    try {
      sc.motor = motor_model_at(described, sc.period_s);
    } catch (const std::invalid_argument& e) {
      src.fail(motor_key("model").IsDefined() ? motor_key("model") : root, "motor.model",
               std::string("cannot discretise the model at control.period_s: ") + e.what());
    }
  }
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
  // An unstable model is almost always a typo in G (the paper's has |eigenvalues| 0.958): refuse
  // it before it runs off to infinity, unless the scenario says it is meant.
  if (!motor.boolean("allow_unstable")) {
    const double radius = sc.motor.G.eigenvalues().cwiseAbs().maxCoeff();
    if (!(radius < 1.0))
      src.fail(motor_key("G").IsDefined() ? motor_key("G") : motor_key("model"), "motor.G",
               "the model is unstable (largest |eigenvalue| " + format_value(radius) +
                   " >= 1: the wheel speed would grow without bound); set motor.allow_unstable: true to run it "
                   "anyway (model " + sc.motor_model_path + ")");
  }
  // A model sampled at another period is converted (d2c by the matrix logarithm, then the
  // zero-order hold at the control period) where that is well defined, and refused with why.
  if (std::abs(sc.motor.Ts_s - sc.period_s) > 1e-12 * sc.period_s) {
    try {
      sc.motor = resample_motor_model(sc.motor, sc.period_s);
    } catch (const std::invalid_argument& e) {
      const YAML::Node period_node = child_of(child_of(root, "control"), "period_s");
      src.fail(period_node.IsDefined() ? period_node : root, "control.period_s",
               "the motor model (Ts_s = " + format_value(sc.motor.Ts_s) + " s, " + sc.motor_model_path +
                   ") cannot be converted to this period: " + e.what());
    }
  }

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
  sc.physics.mesh_collision = physics.string("mesh_collision") == "box" ? PhysicsSettings::MeshCollision::kBox
                                                                      : PhysicsSettings::MeshCollision::kHull;
  sc.physics.friction = resolve_friction_model(fixed["physics"], sc.wheels, resolved_notes);
  // The wheels' limits: the scenario's, else the URDF's <limit> on the wheel joints (the smaller
  // of the two), else the built-in default; scenario.resolved.yaml notes which.
  const auto wheel_limit = [&](ParamSet& section, const std::string& key, double JointModel::*urdf_field,
                               const char* urdf_attribute, double fallback) {
    const std::string name = (&section == &fixed["motor"] ? "motor." : "control.") + key;
    if (section.has(key)) {
      resolved_notes[name] = "from the scenario";
      return section.number(key);
    }
    const double left = sc.robot.joints[sc.wheels.left_joint].*urdf_field;
    const double right = sc.robot.joints[sc.wheels.right_joint].*urdf_field;
    double value = fallback;
    if (left > 0.0 || right > 0.0) {
      value = left > 0.0 && right > 0.0 ? std::min(left, right) : std::max(left, right);
      resolved_notes[name] = std::string("from the URDF: <limit ") + urdf_attribute + "> of the wheel joints";
    } else {
      resolved_notes[name] = std::string("default: the URDF's wheel joints give no <limit ") + urdf_attribute + ">";
    }
    section.set(key, value);
    return value;
  };
  sc.physics.max_wheel_torque_Nm = wheel_limit(fixed["motor"], "max_torque_Nm", &JointModel::effort_limit, "effort", 2.0);
  sc.max_wheel_speed_radps =
      wheel_limit(fixed["control"], "max_wheel_speed_radps", &JointModel::velocity_limit, "velocity", 30.0);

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
    find_controller(sc.controller.choice)->create(sc.controller.params, controller_setup(sc));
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

  // Plant: the robot as it really is. Checked after the disturbance, which the kinematic plant
  // cannot take.
  {
    const ParamSet& plant = fixed["plant"];
    const YAML::Node plant_node = child_of(root, "plant");
    const auto plant_at = [&](const char* k) { return child_of(plant_node, k).IsDefined() ? child_of(plant_node, k) : plant_node; };
    Scenario::PlantSettings& p = sc.plant;
    p.model = plant.string("model") == "kinematic" ? Scenario::PlantSettings::Model::kKinematic
                                                   : Scenario::PlantSettings::Model::kBullet;
    p.wheel_radius_scale_left = plant.number("wheel_radius_scale_left");
    p.wheel_radius_scale_right = plant.number("wheel_radius_scale_right");
    p.track_scale = plant.number("track_scale");
    p.payload_mass_kg = plant.number("payload_mass_kg");
    const NumberList& at = plant.number_list("payload_position_m");
    p.payload_position_m = Eigen::Vector3d(at[0], at[1], at[2]);
    p.motor_gain_scale_left = plant.number("motor_gain_scale_left");
    p.motor_gain_scale_right = plant.number("motor_gain_scale_right");
    p.motor_bandwidth_scale_left = plant.number("motor_bandwidth_scale_left");
    p.motor_bandwidth_scale_right = plant.number("motor_bandwidth_scale_right");
    p.latency_ticks = static_cast<int>(plant.integer("latency_ticks"));
    p.encoder_counts_per_rev = static_cast<int>(plant.integer("encoder_counts_per_rev"));
    p.odometry = plant.boolean("odometry");

    const bool kinematic = p.model == Scenario::PlantSettings::Model::kKinematic;
    if (kinematic && sc.push.duration_s > 0.0 && (sc.push.fx_N != 0.0 || sc.push.fy_N != 0.0)) {
      const YAML::Node d = child_of(root, "disturbance");
      const YAML::Node at_force = child_of(d, "push_force_N").IsDefined() ? child_of(d, "push_force_N") : d;
      src.fail(at_force, "disturbance.push_force_N",
               "plant.model is kinematic, which has no forces: a push would do nothing (use plant.model: bullet)");
    }
    if (kinematic && p.payload_mass_kg > 0.0)
      src.fail(plant_at("payload_mass_kg"), "plant.payload_mass_kg",
               "plant.model is kinematic, which has no masses: a payload would do nothing (use plant.model: bullet)");
    if (fixed["hil"].string("mode") == "plant_on_board") {
      // The real robot is the plant: a simulated mismatch would be silently ignored.
      for (const auto& spec : scenario_schema()) {
        if (spec.name != "plant") continue;
        for (const auto& k : spec.keys)
          if (child_of(plant_node, k.key).IsDefined() && format_value(plant.values().at(k.key)) != format_value(*k.default_value))
            src.fail(child_of(plant_node, k.key), "plant." + k.key,
                     "hil.mode is plant_on_board: the plant is the real robot, its keys cannot be changed");
      }
    }

    p.robot = changed_robot(sc.robot, sc.wheels,
                            PlantGeometryChange{p.wheel_radius_scale_left, p.wheel_radius_scale_right, p.track_scale,
                                                p.payload_mass_kg, p.payload_position_m});
    p.wheels = sc.wheels;
    p.left_wheel_radius_m = round_collision_radius(p.robot.links[p.robot.joints[sc.wheels.left_joint].child_link]);
    p.right_wheel_radius_m = round_collision_radius(p.robot.links[p.robot.joints[sc.wheels.right_joint].child_link]);
    // A skid steer turns on its effective track (the kinematic plant's), scaled as its sides are.
    p.half_track_m = sc.wheels.skid_steer() ? p.track_scale * sc.effective_track_m / 2.0
                                            : (p.robot.joints[sc.wheels.left_joint].origin.translation() -
                                               p.robot.joints[sc.wheels.right_joint].origin.translation()).norm() / 2.0;
    p.wheels.geometry = DiffDriveGeometry{p.left_wheel_radius_m, p.half_track_m};
    const auto motor_for = [&](const char* side, double gain, double bandwidth) {
      try {
        return scaled_motor_model(sc.motor, gain, bandwidth);
      } catch (const std::invalid_argument& e) {
        const std::string key = std::string("motor_bandwidth_scale_") + side;
        src.fail(plant_at(key.c_str()), "plant." + key,
                 std::string("cannot scale the motor model (") + sc.motor_model_path + "): " + e.what());
      }
    };
    p.left_motor = motor_for("left", p.motor_gain_scale_left, p.motor_bandwidth_scale_left);
    p.right_motor = motor_for("right", p.motor_gain_scale_right, p.motor_bandwidth_scale_right);
  }
  // Ground: the plane and the boxes on it, checked against the robot where it starts.
  {
    const ParamSet& ground = fixed["ground"];
    const YAML::Node ground_node = child_of(root, "ground");
    const YAML::Node boxes_node = child_of(ground_node, "boxes");
    Ground& g = sc.physics.ground;
    g.slope_rad = ground.number("slope_rad");
    g.uphill_heading_rad = ground.number("uphill_heading_rad");
    for (const ParamSet& item : fixed_lists["ground.boxes"]) {
      GroundBox box;
      const NumberList& size = item.number_list("size_m");
      const NumberList& at = item.number_list("position_m");
      box.size_m = Eigen::Vector3d(size[0], size[1], size[2]);
      box.position_m = Eigen::Vector2d(at[0], at[1]);
      box.yaw_rad = item.number("yaw_rad");
      if (item.has("friction")) box.friction = item.number("friction");
      g.boxes.push_back(box);
    }
    // The first key that makes the ground other than the level, empty floor, for messages.
    const YAML::Node slope_node = child_of(ground_node, "slope_rad");
    const bool sloped = !g.level();
    const YAML::Node feature = sloped ? (slope_node.IsDefined() ? slope_node : ground_node) : boxes_node;
    const std::string feature_key = sloped ? "ground.slope_rad" : "ground.boxes";
    if (!g.flat() && sc.plant.model == Scenario::PlantSettings::Model::kKinematic)
      src.fail(feature, feature_key,
               "plant.model is kinematic, which has no ground contact: a slope or a box would do nothing (use "
               "plant.model: bullet)");
    if (!g.flat() && fixed["hil"].string("mode") == "plant_on_board")
      src.fail(feature, feature_key, "hil.mode is plant_on_board: the ground is the real robot's floor, not simulated");
    // A box inside the robot at t = 0 would throw it off at the first step. The robot's
    // rectangle seen from above is compared as it is on the level (on a slope its projection is
    // shorter by cos(slope): a conservative test).
    // In the root frame, then about the axle midpoint, the point initial_pose places.
    Eigen::AlignedBox2d reach = robot_footprint(sc.plant.robot, sc.plant.wheels, sc.physics.wheel_sphere_collision);
    reach.translate(-sc.plant.wheels.axle_midpoint);
    const Eigen::Rotation2Dd heading(sc.initial_pose.theta);
    const Eigen::Vector2d start(sc.initial_pose.x, sc.initial_pose.y);
    std::vector<Eigen::Vector2d> outline;
    for (const auto& corner : {Eigen::AlignedBox2d::BottomLeft, Eigen::AlignedBox2d::BottomRight,
                               Eigen::AlignedBox2d::TopRight, Eigen::AlignedBox2d::TopLeft})
      outline.push_back(start + heading * reach.corner(corner));
    const auto mm = [](double metres) {  // the footprint to the millimetre, for the message
      char text[32];
      std::snprintf(text, sizeof text, "%.3f", metres);
      return std::string(text);
    };
    for (std::size_t i = 0; i < g.boxes.size(); ++i)
      if (convex_polygons_overlap(outline, g.box_footprint(g.boxes[i])))
        src.fail(boxes_node[i], "ground.boxes[" + std::to_string(i) + "]",
                 "overlaps the robot at initial_pose (x " + format_value(sc.initial_pose.x) + ", y " +
                     format_value(sc.initial_pose.y) + ", theta " + format_value(sc.initial_pose.theta) +
                     "), whose footprint reaches from " + mm(reach.min().x()) + " to " + mm(reach.max().x()) +
                     " m along its x and " + mm(reach.min().y()) + " to " + mm(reach.max().y()) +
                     " m along its y from the axle midpoint: move the box or the robot");
  }
  sc.write_trajectory = fixed["output"].boolean("trajectory");
  sc.render = fixed["render"];
  sc.hil = fixed["hil"];
  sc.compute_delay = load_compute_delay(fixed["control"], child_of(root, "control"), sc, src);
  sc.metrics = load_metrics_section(fixed["metrics"], sc.duration_s, child_of(root, "metrics"), src);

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
      if (!sc.plugins.empty()) {
        out << YAML::Key << "plugins" << YAML::Value << YAML::BeginSeq;
        for (const auto& p : sc.plugins) out << YAML::DoubleQuoted << p;
        out << YAML::EndSeq;
      }
      continue;
    }
    out << YAML::Key << section.name << YAML::Value << YAML::BeginMap;
    if (section.selector.empty()) {
      emit_set(out, section.keys, fixed[section.name], section.name + ".", resolved_notes);
      for (const auto& list : section.lists) {
        const std::vector<ParamSet>& items = fixed_lists[section.name + "." + list.key];
        out << YAML::Key << list.key << YAML::Value;
        if (items.empty()) out << YAML::Flow;  // "boxes: []"; else one flow mapping per line
        out << YAML::BeginSeq;
        for (const auto& item : items) {
          out << YAML::Flow << YAML::BeginMap;
          emit_set(out, list.item_keys, item);
          out << YAML::EndMap;
        }
        out << YAML::EndSeq;
      }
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
  std::string warnings;
  for (const auto& w : sc.warnings) warnings += "# warning: " + w + "\n";
  sc.resolved_yaml = warnings + out.c_str() + "\n";
  return sc;
}

}  // namespace

}  // namespace trackbench
