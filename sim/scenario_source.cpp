#include "sim/scenario_source.h"

#include <filesystem>
#include <optional>
#include <system_error>
#include <vector>

#include "core/error.h"
#include "sim/install_paths.h"

namespace fs = std::filesystem;

namespace trackbench {

std::string Source::where(const YAML::Node& node, const std::string& key_path) const {
  for (const auto& [path, text] : overrides) {
    if (key_path == path || key_path.rfind(path + ".", 0) == 0 || key_path.rfind(path + "[", 0) == 0 ||
        path.rfind(key_path + ".", 0) == 0)
      return text;
  }
  if (node.IsDefined() && !node.Mark().is_null()) return file + ":" + std::to_string(node.Mark().line + 1);
  return file;
}

void Source::fail(const YAML::Node& node, const std::string& key_path, const std::string& what) const {
  throw ConfigError(where(node, key_path) + ": " + key_path + ": " + what);
}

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
  if (n.Tag() == "!") return "'" + n.Scalar() + "' (quoted: a string)";
  return "'" + n.Scalar() + "'";
}

bool quoted(const YAML::Node& n) { return n.Tag() == "!" || n.Tag() == "tag:yaml.org,2002:str"; }

bool scalar_number(const YAML::Node& n, double& out) {
  if (!n.IsScalar() || quoted(n)) return false;
  return YAML::convert<double>::decode(n, out);
}

std::string resolve_path(const Source& src, const YAML::Node& node, const std::string& key_path,
                         const std::string& value) {
  // The system would read "a\0b" as "a": a different file from the one named.
  if (value.find('\0') != std::string::npos)
    src.fail(node, key_path, "'" + ConfigError::one_line(value) + "': a file name cannot hold a NUL byte");
  std::vector<fs::path> candidates;
  const fs::path p(value);
  std::vector<std::string> data_looked;
  std::optional<std::string> data;
  if (p.is_absolute()) {
    candidates.push_back(p);
  } else {
    candidates.push_back(fs::absolute(fs::path(src.file).parent_path() / p));
    data = find_data_dir(&data_looked);
    if (data) candidates.push_back(fs::path(*data) / p);
  }
  std::error_code ec;
  for (const auto& c : candidates)
    if (fs::is_regular_file(c, ec)) return fs::weakly_canonical(c).string();
  std::string tried;
  for (const auto& c : candidates) tried += (tried.empty() ? "" : ", ") + c.lexically_normal().string();
  // Found nowhere while the installation has no data folder: that, not the key, is the fault.
  if (!p.is_absolute() && !data) {
    std::string looked;
    for (const auto& l : data_looked) looked += (looked.empty() ? "" : "; ") + l;
    throw InstallError(src.where(node, key_path) + ": " + key_path + ": no such file '" + value + "' (looked for " +
                       tried + ") and no trackbench data folder (looked for " + looked +
                       "): reinstall, or set TRACKBENCH_DATA_DIR");
  }
  src.fail(node, key_path, "no such file '" + value + "' (looked for " + tried + ")");
}

}  // namespace trackbench
