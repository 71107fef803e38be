// What the scenario loader's sections share (sim/scenario.cpp and the section files beside it):
// where a value came from, so that every message names the file and line (or the --set), and
// yaml-cpp look-ups without its traps. Private to sim/: not part of the installed interface.
#pragma once

#include <yaml-cpp/yaml.h>

#include <map>
#include <string>

namespace trackbench {

struct Source {
  std::string file;
  std::map<std::string, std::string> overrides;  // key path -> "--set path=value"

  // "FILE:LINE" of the node, or the --set that gave `key_path` (or a key above or below it).
  std::string where(const YAML::Node& node, const std::string& key_path) const;
  // Throws ConfigError "WHERE: key_path: what".
  [[noreturn]] void fail(const YAML::Node& node, const std::string& key_path, const std::string& what) const;
};

// n[key] without yaml-cpp's traps: const lookups of a missing key give an invalid node whose
// type queries throw. Returns an undefined node when n is not a mapping or has no such key.
YAML::Node child_of(const YAML::Node& n, const std::string& key);
// "nothing (null)", "a list", "a mapping", "'text'" or "'text' (quoted: a string)".
std::string describe(const YAML::Node& n);
// A quoted scalar ('0.01') is a string in YAML: never read as a number or a bool.
bool quoted(const YAML::Node& n);
// An unquoted scalar that reads as a double.
bool scalar_number(const YAML::Node& n, double& out);

// The file a scenario key names: absolute, else beside the scenario file, else in the data folder
// (sim/install_paths.h); canonical. Fails naming the key for a NUL in the name or a file found nowhere.
std::string resolve_path(const Source& src, const YAML::Node& node, const std::string& key_path,
                         const std::string& value);

}  // namespace trackbench
