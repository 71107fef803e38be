#include "sim/install_paths.h"

#include <dlfcn.h>
#include <link.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "core/error.h"

namespace fs = std::filesystem;

// The install layout, relative (sim/CMakeLists.txt): from <prefix>/bin to the data folder, and from
// the Python package's folder (<prefix>/lib/python3.X/dist-packages/trackbench) to it.
#ifndef TRACKBENCH_DATA_FROM_PROGRAM
#error "TRACKBENCH_DATA_FROM_PROGRAM: the data folder relative to the program's folder (sim/CMakeLists.txt)"
#endif
#ifndef TRACKBENCH_DATA_FROM_MODULE
#error "TRACKBENCH_DATA_FROM_MODULE: the data folder relative to the Python module's folder (sim/CMakeLists.txt)"
#endif

namespace trackbench {

namespace {

// The name CMake gives the marker at the build root (CMakeLists.txt).
constexpr const char* kBuildMarker = "trackbench-build-tree.txt";

// An object of this file: its address says which loaded object (program or .so) this code is in.
const char kAnchor = 0;

// The loaded object that holds this code: the program's link map has an empty name.
const link_map* this_object() {
  Dl_info info{};
  void* extra = nullptr;
  if (dladdr1(&kAnchor, &info, &extra, RTLD_DL_LINKMAP) == 0) return nullptr;
  return static_cast<const link_map*>(extra);
}

// Empty when /proc is not mounted: then only TRACKBENCH_DATA_DIR can name the data folder.
std::string program_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

// "key=value" lines; the first of `key`.
std::string marker_value(const fs::path& marker, const std::string& key) {
  std::ifstream in(marker);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key + "=", 0) == 0) return line.substr(key.size() + 1);
  return "";
}

bool is_folder(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

}  // namespace

bool running_in_program() {
  const link_map* map = this_object();
  return map == nullptr || map->l_name == nullptr || map->l_name[0] == '\0';
}

std::string binary_dir() {
  if (running_in_program()) return program_dir();
  std::error_code ec;
  const fs::path so = fs::weakly_canonical(fs::absolute(this_object()->l_name), ec);
  return ec ? std::string() : so.parent_path().string();
}

std::optional<BuildTree> find_build_tree() {
  std::error_code ec;
  for (fs::path dir = binary_dir(); !dir.empty(); dir = dir.parent_path()) {
    const fs::path marker = dir / kBuildMarker;
    if (fs::is_regular_file(marker, ec))
      return BuildTree{marker.string(), marker_value(marker, "source_dir"), marker_value(marker, "python_dir")};
    if (dir == dir.root_path()) break;
  }
  return std::nullopt;
}

std::optional<std::string> find_data_dir(std::vector<std::string>* looked) {
  auto tried = [&](const std::string& what) {
    if (looked) looked->push_back(what);
  };
  // The variable wins, and is not second-guessed: a wrong one is said, not worked around.
  if (const char* env = std::getenv("TRACKBENCH_DATA_DIR"); env && *env) {
    tried(std::string(env) + " (TRACKBENCH_DATA_DIR)");
    return is_folder(env) ? std::optional<std::string>(env) : std::nullopt;
  }
  // An installed copy first: a prefix inside a build tree still uses its own files.
  const std::string here = binary_dir();
  if (here.empty()) {
    tried("the installed copy (the program's folder is unknown: /proc/self/exe cannot be read)");
    return std::nullopt;
  }
  const fs::path installed =
      (fs::path(here) / (running_in_program() ? TRACKBENCH_DATA_FROM_PROGRAM : TRACKBENCH_DATA_FROM_MODULE))
          .lexically_normal();
  tried(installed.string());
  if (is_folder(installed / "models")) return installed.string();
  if (const auto tree = find_build_tree()) {
    tried(tree->source_dir + " (the source tree, from " + tree->marker + ")");
    if (is_folder(fs::path(tree->source_dir) / "models")) return tree->source_dir;
  } else {
    tried(std::string("a build tree's ") + kBuildMarker + " above " + here);
  }
  return std::nullopt;
}

std::string data_dir() {
  std::vector<std::string> looked;
  if (auto dir = find_data_dir(&looked)) return *dir;
  std::string where;
  for (const auto& l : looked) where += (where.empty() ? "" : "; ") + l;
  throw InstallError("no trackbench data folder (models/, scenarios/, scripts/): looked for " + where +
                     "; reinstall, or set TRACKBENCH_DATA_DIR to the folder");
}

std::string installed_file(const std::string& relative) {
  const fs::path file = fs::path(data_dir()) / relative;
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    throw InstallError("missing installed file " + relative + ": looked for " + file.string() +
                       " (the data folder; TRACKBENCH_DATA_DIR names another); reinstall trackbench");
  return file.string();
}

std::string resolve_data_path(const std::string& path) {
  std::error_code ec;
  if (path.empty() || fs::exists(path, ec) || fs::path(path).is_absolute()) return path;
  const auto dir = find_data_dir();
  if (!dir) return path;
  const fs::path in_data = fs::path(*dir) / path;
  return fs::exists(in_data, ec) ? in_data.string() : path;
}

}  // namespace trackbench
