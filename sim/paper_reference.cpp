// `paper_reference:`: the paper's figures to print beside a comparison's, and the check that a
// run is still the paper's setup before they are printed beside it.
#include <cmath>
#include <functional>

#include "sim/scenario_sections.h"

namespace trackbench {

std::map<std::string, std::vector<std::pair<std::string, double>>> load_paper_reference(
    const YAML::Node& ref, const std::vector<std::string>& run_names, const Source& src) {
  std::map<std::string, std::vector<std::pair<std::string, double>>> out;
  if (!ref.IsDefined()) return out;
  if (!ref.IsMap()) src.fail(ref, "paper_reference", "expected {run name: {metric: value}}, got " + describe(ref));
  for (const auto& run : ref) {
    const std::string run_name = run.first.Scalar();
    bool found = false;
    for (const auto& r : run_names) found = found || r == run_name;
    if (!found) src.fail(run.first, "paper_reference." + run_name, "no run of this name in compare");
    if (!run.second.IsMap()) src.fail(run.second, "paper_reference." + run_name, "expected {metric: value}");
    for (const auto& m : run.second) {
      double v;
      const std::string key = "paper_reference." + run_name + "." + m.first.Scalar();
      if (!scalar_number(m.second, v) || !std::isfinite(v))
        src.fail(m.second, key, "expected a number, got " + describe(m.second));
      out[run_name].emplace_back(m.first.Scalar(), v);
    }
  }
  return out;
}

namespace {

// key.path -> the value's text, for every leaf of a resolved scenario (lists as their flow text).
std::map<std::string, std::string> leaves(const YAML::Node& n) {
  std::map<std::string, std::string> out;
  const std::function<void(const YAML::Node&, const std::string&)> walk = [&](const YAML::Node& node,
                                                                             const std::string& path) {
    if (node.IsMap()) {
      for (const auto& kv : node) walk(kv.second, path.empty() ? kv.first.Scalar() : path + "." + kv.first.Scalar());
      return;
    }
    YAML::Emitter e;
    e << YAML::Flow << node;
    out[path] = e.c_str();
  };
  walk(n, "");
  return out;
}

// Keys that change what a run writes but not what it measures.
bool changes_no_result(const std::string& key) {
  return key == "name" || key == "description" || key.rfind("output.", 0) == 0 || key.rfind("render.", 0) == 0;
}

}  // namespace

std::vector<std::string> setup_differences(const std::string& resolved, const std::string& paper_resolved) {
  const auto ours = leaves(YAML::Load(resolved)), paper = leaves(YAML::Load(paper_resolved));
  std::vector<std::string> out;
  for (const auto& [key, value] : ours) {
    if (changes_no_result(key)) continue;
    const auto it = paper.find(key);
    if (it == paper.end())
      out.push_back(key + " " + value + " (not in the paper's setup)");
    else if (it->second != value)
      out.push_back(key + " " + value + " (the paper's " + it->second + ")");
  }
  for (const auto& [key, value] : paper)
    if (!changes_no_result(key) && !ours.count(key)) out.push_back(key + " not set (the paper's " + value + ")");
  return out;
}

}  // namespace trackbench
