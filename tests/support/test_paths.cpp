#include "tests/support/test_paths.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace fs = std::filesystem;

namespace trackbench::testing {

namespace {

// Deliberately not sim/install_paths.h's find_build_tree(), which walks up to the marker the
// programs use: InstallPaths.* check that lookup against this one, so this one must not be it.
fs::path find_build_root() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("test paths: cannot read /proc/self/exe: " + ec.message());
  for (fs::path dir = self.parent_path(); !dir.empty(); dir = dir.parent_path()) {
    if (fs::is_regular_file(dir / "CMakeCache.txt", ec)) return dir;
    if (dir == dir.root_path()) break;
  }
  throw std::runtime_error("test paths: no CMakeCache.txt above " + self.string() +
                           " (a test binary runs inside the build tree that made it)");
}

std::string read_source_dir(const fs::path& build_root) {
  std::ifstream in(build_root / "CMakeCache.txt");
  const std::string key = "CMAKE_HOME_DIRECTORY:INTERNAL=";
  for (std::string line; std::getline(in, line);)
    if (line.compare(0, key.size(), key) == 0) return line.substr(key.size());
  throw std::runtime_error("test paths: " + (build_root / "CMakeCache.txt").string() + " has no " + key);
}

}  // namespace

const std::string& binary_dir() {
  static const std::string dir = find_build_root().string();
  return dir;
}

const std::string& source_dir() {
  static const std::string dir = read_source_dir(binary_dir());
  return dir;
}

std::string built(const std::string& relative) { return (fs::path(binary_dir()) / relative).string(); }

fs::path scratch_dir(const std::string& area, const std::string& name) {
  const auto dir = fs::path(binary_dir()) / area / "scratch" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::size_t count_lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

}  // namespace trackbench::testing
