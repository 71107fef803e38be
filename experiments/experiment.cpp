#include "experiments/experiment.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <set>

#include "core/error.h"
#include "sim/metrics.h"

namespace trackbench::experiments {

namespace {

// ---- deterministic random numbers ------------------------------------------------------------
// SplitMix64 (Steele, Lea and Flood 2014): a counter-based stream, so that the draw of (seed,
// trial, key) needs no state carried from other trials.
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

class Stream {
 public:
  Stream(std::uint64_t seed, std::int64_t trial, const std::string& key)
      : state_(splitmix64(splitmix64(seed) ^ splitmix64(static_cast<std::uint64_t>(trial) + 0x632be59bd9b4e019ULL)) ^
               fnv1a64(key)) {}
  // Uniform on [0, 1) with 53 random bits.
  double uniform() {
    state_ += 0x9e3779b97f4a7c15ULL;
    return static_cast<double>(splitmix64(state_) >> 11) * 0x1.0p-53;
  }
  // Standard normal by Box-Muller (one of the pair; 1 - u keeps the log finite).
  double normal() {
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::uint64_t state_;
};

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// ---- the experiment: block -------------------------------------------------------------------

struct Reader {
  std::string file;
  std::string where(const YAML::Node& n) const {
    return n.Mark().is_null() ? file : file + ":" + std::to_string(n.Mark().line + 1);
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& key, const std::string& what) const {
    throw ConfigError(where(n) + ": " + key + ": " + what);
  }
  double number(const YAML::Node& n, const std::string& key) const {
    double v = 0.0;
    if (!n.IsDefined()) fail(n, key, "required key is missing");
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v))
      fail(n, key, "expected a finite number, got " + (n.IsScalar() ? "'" + n.Scalar() + "'" : std::string("a ") +
                                                                           (n.IsSequence() ? "list" : "mapping")));
    return v;
  }
  std::int64_t integer(const YAML::Node& n, const std::string& key, std::int64_t min, std::int64_t max) const {
    std::int64_t v = 0;
    if (!n.IsScalar() || !YAML::convert<std::int64_t>::decode(n, v))
      fail(n, key, "expected a whole number, got " + (n.IsScalar() ? "'" + n.Scalar() + "'" : std::string("a list or mapping")));
    if (v < min || v > max)
      fail(n, key, "expected a whole number in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " +
                       std::to_string(v));
    return v;
  }
};

YAML::Node child(const YAML::Node& map, const std::string& key) {
  if (map.IsMap())
    for (const auto& kv : map)
      if (kv.first.Scalar() == key) return kv.second;
  return YAML::Node(YAML::NodeType::Undefined);
}

void only_keys(const Reader& r, const YAML::Node& map, const std::string& prefix, const std::set<std::string>& allowed) {
  for (const auto& kv : map) {
    if (allowed.count(kv.first.Scalar())) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    r.fail(kv.first, prefix + kv.first.Scalar(), "unknown key (known: " + list + ")");
  }
}

// Writes n so that parsing the text gives n back: a quoted scalar stays quoted (the strings
// "null", "~", "a: b", "x #comment" stay those strings), a plain one plain, a null null.
void emit_exact(YAML::Emitter& out, const YAML::Node& n) {
  if (n.IsSequence()) {
    out << YAML::BeginSeq;
    for (const auto& e : n) emit_exact(out, e);
    out << YAML::EndSeq;
  } else if (n.IsMap()) {
    out << YAML::BeginMap;
    for (const auto& kv : n) {
      out << YAML::Key;
      emit_exact(out, kv.first);
      out << YAML::Value;
      emit_exact(out, kv.second);
    }
    out << YAML::EndMap;
  } else if (n.IsScalar()) {
    // yaml-cpp tags a quoted scalar "!" (a plain one "?"): only a plain scalar may be read as
    // null, a bool or a number.
    if (!n.Tag().empty() && n.Tag() != "?") out << YAML::DoubleQuoted;
    out << n.Scalar();
  } else {
    out << YAML::Null;
  }
}

// A value as the YAML text an override takes, parsed by the run exactly as the block's node.
std::string yaml_text(const YAML::Node& n) {
  YAML::Emitter out;
  out << YAML::Flow;
  emit_exact(out, n);
  return out.c_str();
}

// A value as trials.csv records it: a scalar's text as written (without its quotes), a list or
// mapping in flow style.
std::string recorded_text(const YAML::Node& n) { return n.IsScalar() ? n.Scalar() : yaml_text(n); }

// Keys an experiment may not vary: they are the experiment's own.
void check_varied_key(const Reader& r, const YAML::Node& at, const std::string& prefix, const std::string& key) {
  if (key == "seed") r.fail(at, prefix + key, "the runs' seed comes from experiment.seed and the trial");
  if (key == "name" || key.rfind("name.", 0) == 0) r.fail(at, prefix + key, "run names are the compare entries'");
  const std::string head = key.substr(0, key.find('.'));
  if (head == "compare" || head == "paper_reference" || head == "experiment" || head == "plugins")
    r.fail(at, prefix + key, "'" + head + "' cannot be varied");
}

GridAxis read_axis(const Reader& r, const YAML::Node& key_node, const YAML::Node& v) {
  GridAxis axis;
  axis.key = key_node.Scalar();
  axis.where = r.where(key_node);
  const std::string path = "experiment.grid." + axis.key;
  if (v.IsSequence()) {
    if (v.size() == 0) r.fail(v, path, "expected at least one value");
    for (const auto& e : v) {
      axis.values.push_back(recorded_text(e));
      axis.yaml.push_back(yaml_text(e));
    }
  } else if (v.IsMap()) {
    only_keys(r, v, path + ".", {"from", "to", "steps", "scale"});
    const double from = r.number(child(v, "from"), path + ".from");
    const double to = r.number(child(v, "to"), path + ".to");
    if (!child(v, "steps").IsDefined()) r.fail(v, path + ".steps", "required key is missing");
    const std::int64_t steps = r.integer(child(v, "steps"), path + ".steps", 1, 100000);
    const YAML::Node scale = child(v, "scale");
    const std::string s = scale.IsDefined() ? scale.Scalar() : "linear";
    if (s != "linear" && s != "log") r.fail(scale, path + ".scale", "expected linear or log, got '" + s + "'");
    if (s == "log" && !(from > 0 && to > 0)) r.fail(v, path, "a log range needs from > 0 and to > 0");
    for (std::int64_t i = 0; i < steps; ++i) {
      const double f = steps == 1 ? 0.0 : static_cast<double>(i) / static_cast<double>(steps - 1);
      const double x = s == "log" ? std::exp(std::log(from) + f * (std::log(to) - std::log(from))) : from + f * (to - from);
      // The ends exactly as written, whatever the rounding of the formula.
      axis.values.push_back(number_to_text(i == 0 ? from : i == steps - 1 ? to : x));
      axis.yaml.push_back(axis.values.back());
    }
  } else {
    r.fail(v, path, "expected a list of values or {from, to, steps[, scale]}");
  }
  return axis;
}

Draw read_draw(const Reader& r, const YAML::Node& key_node, const YAML::Node& v) {
  Draw d;
  d.key = key_node.Scalar();
  d.where = r.where(key_node);
  const std::string path = "experiment.draws." + d.key;
  if (!v.IsMap()) r.fail(v, path, "expected {dist: uniform|uniform_int|normal|truncated_normal|log_uniform|choice, ...}");
  const YAML::Node dist = child(v, "dist");
  if (!dist.IsDefined() || !dist.IsScalar()) r.fail(v, path + ".dist", "required key is missing");
  const std::string name = dist.Scalar();
  if (name == "uniform" || name == "log_uniform" || name == "uniform_int") {
    only_keys(r, v, path + ".", {"dist", "low", "high"});
    d.dist = name == "log_uniform" ? Draw::Dist::kLogUniform : Draw::Dist::kUniform;
    d.low = r.number(child(v, "low"), path + ".low");
    d.high = r.number(child(v, "high"), path + ".high");
    if (!(d.low <= d.high)) r.fail(child(v, "high"), path + ".high", "must be >= low");
    if (d.dist == Draw::Dist::kLogUniform && !(d.low > 0)) r.fail(child(v, "low"), path + ".low", "must be > 0 for log_uniform");
    if (name == "uniform_int") {
      // Whole numbers low..high, each equally likely: a choice of the values.
      if (d.low != std::floor(d.low) || d.high != std::floor(d.high) || d.high - d.low > 1e6)
        r.fail(v, path, "uniform_int needs whole low and high at most 1e6 apart");
      d.dist = Draw::Dist::kChoice;
      for (double x = d.low; x <= d.high; x += 1.0) d.choices.push_back(number_to_text(x));
      d.choice_yaml = d.choices;
    }
  } else if (name == "normal" || name == "truncated_normal") {
    const bool truncated = name == "truncated_normal";
    only_keys(r, v, path + ".", truncated ? std::set<std::string>{"dist", "mean", "std", "low", "high"}
                                          : std::set<std::string>{"dist", "mean", "std"});
    d.dist = truncated ? Draw::Dist::kTruncatedNormal : Draw::Dist::kNormal;
    d.mean = r.number(child(v, "mean"), path + ".mean");
    d.std = r.number(child(v, "std"), path + ".std");
    if (!(d.std >= 0)) r.fail(child(v, "std"), path + ".std", "must be >= 0");
    if (truncated) {
      d.low = r.number(child(v, "low"), path + ".low");
      d.high = r.number(child(v, "high"), path + ".high");
      if (!(d.low < d.high)) r.fail(child(v, "high"), path + ".high", "must be > low");
      // Drawn by rejection: refuse bounds that would reject almost every draw.
      const double p = d.std == 0 ? (d.mean >= d.low && d.mean <= d.high ? 1.0 : 0.0)
                                  : normal_cdf((d.high - d.mean) / d.std) - normal_cdf((d.low - d.mean) / d.std);
      if (!(p >= 1e-3))
        r.fail(v, path, "[low, high] holds less than 0.1 % of the normal's mass (" + number_to_text(p) + ")");
    }
  } else if (name == "choice") {
    only_keys(r, v, path + ".", {"dist", "values"});
    d.dist = Draw::Dist::kChoice;
    const YAML::Node values = child(v, "values");
    if (!values.IsSequence() || values.size() == 0) r.fail(values.IsDefined() ? values : v, path + ".values", "expected a list of values");
    for (const auto& e : values) {
      d.choices.push_back(recorded_text(e));
      d.choice_yaml.push_back(yaml_text(e));
    }
  } else {
    r.fail(dist, path + ".dist", "unknown distribution '" + name +
                                     "' (known: uniform, uniform_int, normal, truncated_normal, log_uniform, choice)");
  }
  return d;
}

// The path of an override inside the experiment: block as the block's own keys. Grid and draw
// keys hold dots themselves (`reference.period_s`), so they are what lies between the section
// and a known sub-key: experiment.draws.plant.track_scale.std -> {draws, plant.track_scale, std}.
std::vector<std::string> block_path(const std::string& path) {
  const std::string rest = path.substr(std::string("experiment.").size());
  const auto dot = rest.find('.');
  const std::string section = rest.substr(0, dot);
  if (dot != std::string::npos && section == "min_effect") return {section, rest.substr(dot + 1)};
  if (dot == std::string::npos || (section != "grid" && section != "draws")) return {rest};
  std::string key = rest.substr(dot + 1);
  static const std::set<std::string> sub = {"from", "to", "steps", "scale", "dist", "low", "high", "mean", "std", "values"};
  const auto last = key.rfind('.');
  if (last != std::string::npos && sub.count(key.substr(last + 1))) return {section, key.substr(0, last), key.substr(last + 1)};
  return {section, key};
}

// `node` with `value` at `parts`, the mappings along the way copied (the file's nodes untouched).
YAML::Node set_at(const YAML::Node& node, const std::vector<std::string>& parts, std::size_t i, const YAML::Node& value) {
  YAML::Node copy(YAML::NodeType::Map);
  if (node.IsMap())
    for (const auto& kv : node) copy[kv.first] = kv.second;
  copy[parts[i]] = i + 1 == parts.size() ? value : set_at(child(node, parts[i]), parts, i + 1, value);
  return copy;
}

}  // namespace

// FNV-1a 64 (Fowler, Noll, Vo): stable where std::hash may differ between library versions.
std::uint64_t fnv1a64(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

const char* to_string(Draw::Dist dist) {
  switch (dist) {
    case Draw::Dist::kUniform: return "uniform";
    case Draw::Dist::kNormal: return "normal";
    case Draw::Dist::kTruncatedNormal: return "truncated_normal";
    case Draw::Dist::kLogUniform: return "log_uniform";
    case Draw::Dist::kChoice: return "choice";
  }
  return "?";
}

const char* to_string(KeepLogs keep) {
  switch (keep) {
    case KeepLogs::kNone: return "none";
    case KeepLogs::kFailed: return "failed";
    case KeepLogs::kAll: return "all";
  }
  return "?";
}

std::int64_t ExperimentSpec::grid_points() const {
  std::int64_t n = 1;
  for (const auto& axis : grid) n *= static_cast<std::int64_t>(axis.values.size());
  return n;
}

ExperimentSpec load_experiment(const std::string& path, const std::vector<Override>& overrides) {
  // Within the limits of any scenario file (size, nodes) before yaml-cpp builds a node.
  const std::string file_text = read_yaml_text(path);
  YAML::Node root;
  try {
    root = YAML::Load(file_text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  const Reader r{path};
  ExperimentSpec spec;
  spec.scenario_path = path;
  YAML::Node block = child(root, "experiment");
  for (const auto& o : overrides) {
    if (o.path.rfind("experiment.", 0) != 0) continue;
    const std::string text = "--set " + o.path + "=" + o.value;
    YAML::Node value;
    try {
      value = YAML::Load(o.value);
    } catch (const YAML::ParserException& e) {
      throw ConfigError(text + ": " + o.path + ": malformed YAML value: " + e.msg);
    }
    if (block.IsDefined() && !block.IsMap()) throw ConfigError(text + ": experiment: is not a mapping in " + path);
    block = set_at(block, block_path(o.path), 0, value);
  }
  for (const auto& o : overrides)
    if (o.path == "experiment") throw ConfigError("--set experiment=...: experiment: set its keys one by one (--set experiment.trials=20)");
  if (!block.IsDefined())
    throw ConfigError(path + ": experiment: this file has no experiment: block (see docs/experiments.md)");
  if (!block.IsMap()) r.fail(block, "experiment", "expected a mapping (trials, seed, grid, draws, keep_logs, min_effect)");
  only_keys(r, block, "experiment.", {"trials", "seed", "grid", "draws", "keep_logs", "min_effect"});
  if (child(block, "trials").IsDefined()) spec.trials = r.integer(child(block, "trials"), "experiment.trials", 1, 10000000);
  if (child(block, "seed").IsDefined())
    spec.seed = static_cast<std::uint64_t>(
        r.integer(child(block, "seed"), "experiment.seed", 0, std::numeric_limits<std::int64_t>::max()));
  std::set<std::string> varied;
  const YAML::Node grid = child(block, "grid");
  if (grid.IsDefined()) {
    if (!grid.IsMap()) r.fail(grid, "experiment.grid", "expected {key: [values] or {from, to, steps}}");
    for (const auto& kv : grid) {
      check_varied_key(r, kv.first, "experiment.grid.", kv.first.Scalar());
      if (!varied.insert(kv.first.Scalar()).second) r.fail(kv.first, "experiment.grid." + kv.first.Scalar(), "given twice");
      spec.grid.push_back(read_axis(r, kv.first, kv.second));
    }
  }
  const YAML::Node draws = child(block, "draws");
  if (draws.IsDefined()) {
    if (!draws.IsMap()) r.fail(draws, "experiment.draws", "expected {key: {dist: ..., ...}}");
    for (const auto& kv : draws) {
      check_varied_key(r, kv.first, "experiment.draws.", kv.first.Scalar());
      if (!varied.insert(kv.first.Scalar()).second)
        r.fail(kv.first, "experiment.draws." + kv.first.Scalar(), "already varied (in the grid or the draws)");
      spec.draws.push_back(read_draw(r, kv.first, kv.second));
    }
  }
  const YAML::Node keep = child(block, "keep_logs");
  if (keep.IsDefined()) {
    const std::string k = keep.IsScalar() ? keep.Scalar() : "";
    if (k == "none") spec.keep_logs = KeepLogs::kNone;
    else if (k == "failed") spec.keep_logs = KeepLogs::kFailed;
    else if (k == "all") spec.keep_logs = KeepLogs::kAll;
    else r.fail(keep, "experiment.keep_logs", "expected none, failed or all, got '" + k + "'");
  }
  // The smallest difference that matters, per compared metric (its default: metric_table()).
  const YAML::Node min_effect = child(block, "min_effect");
  if (min_effect.IsDefined()) {
    if (!min_effect.IsMap()) r.fail(min_effect, "experiment.min_effect", "expected {metric: smallest difference}");
    for (const auto& kv : min_effect) {
      const std::string key = "experiment.min_effect." + kv.first.Scalar();
      const MetricInfo* info = find_metric_info(kv.first.Scalar());
      if (!info || info->name.back() == '*')
        r.fail(kv.first, key, "no such metric (docs/outputs.md lists them)");
      if (info->kind != MetricInfo::Kind::kLowerBetter && info->kind != MetricInfo::Kind::kCensored)
        r.fail(kv.first, key, "is not compared by its size (" + to_string(info->kind) + ")");
      const double v = r.number(kv.second, key);
      if (!(v > 0.0)) r.fail(kv.second, key, "expected a number > 0 (in " + (info->unit.empty() ? std::string("the metric's unit") : info->unit) + ")");
      spec.min_effect[info->name] = v;
    }
  }
  if (spec.cells() > 100000000) r.fail(block, "experiment", "more than 1e8 cells (grid points x trials)");
  return spec;
}

std::uint64_t trial_seed(std::uint64_t experiment_seed, std::int64_t trial) {
  // Kept below 2^62 so that it reads back as the scenario's (signed) integer seed.
  return splitmix64(splitmix64(experiment_seed) ^ static_cast<std::uint64_t>(trial)) >> 2;
}

double draw_number(const Draw& d, std::uint64_t experiment_seed, std::int64_t trial) {
  Stream s(experiment_seed, trial, d.key);
  switch (d.dist) {
    case Draw::Dist::kUniform: return d.low + (d.high - d.low) * s.uniform();
    case Draw::Dist::kLogUniform: return std::exp(std::log(d.low) + (std::log(d.high) - std::log(d.low)) * s.uniform());
    case Draw::Dist::kNormal: return d.mean + d.std * s.normal();
    case Draw::Dist::kTruncatedNormal:
      // Rejection; load_experiment made sure at least 0.1 % of draws are accepted.
      for (int attempt = 0; attempt < 1000000; ++attempt) {
        const double x = d.mean + d.std * s.normal();
        if (x >= d.low && x <= d.high) return x;
      }
      return d.mean < d.low ? d.low : d.mean > d.high ? d.high : d.mean;
    case Draw::Dist::kChoice: {
      const auto n = static_cast<double>(d.choices.size());
      return std::min(std::floor(s.uniform() * n), n - 1.0);  // the index of the choice
    }
  }
  return 0.0;
}

Cell make_cell(const ExperimentSpec& spec, std::int64_t index) {
  Cell c;
  c.index = index;
  c.grid_point = index / spec.trials;
  c.trial = index % spec.trials;
  c.seed = trial_seed(spec.seed, c.trial);
  c.overrides.push_back({"seed", std::to_string(c.seed), "experiment.seed (trial " + std::to_string(c.trial) + ")"});
  // The grid point's coordinates, the last axis varying fastest.
  std::int64_t rest = c.grid_point;
  std::vector<std::size_t> at(spec.grid.size());
  for (std::size_t i = spec.grid.size(); i-- > 0;) {
    const auto n = static_cast<std::int64_t>(spec.grid[i].values.size());
    at[i] = static_cast<std::size_t>(rest % n);
    rest /= n;
  }
  for (std::size_t i = 0; i < spec.grid.size(); ++i) {
    const GridAxis& axis = spec.grid[i];
    const std::string& yaml = axis.yaml[at[i]];
    c.values.emplace_back(axis.key, axis.values[at[i]]);
    c.overrides.push_back({axis.key, yaml, axis.where + ": experiment.grid." + axis.key + " = " + yaml});
  }
  for (const auto& d : spec.draws) {
    const double x = draw_number(d, spec.seed, c.trial);
    const bool choice = d.dist == Draw::Dist::kChoice;
    const auto k = static_cast<std::size_t>(x);
    const std::string value = choice ? d.choices[k] : number_to_text(x);
    const std::string yaml = choice ? d.choice_yaml[k] : value;
    c.values.emplace_back(d.key, value);
    c.overrides.push_back({d.key, yaml,
                           d.where + ": experiment.draws." + d.key + " = " + yaml + " (trial " + std::to_string(c.trial) + ")"});
  }
  return c;
}

}  // namespace trackbench::experiments
