// Where the files a URDF names are: `package://NAME/rel/path` (ROS), `file:///abs/path` and plain
// paths (relative to the URDF's folder). docs/physics.md, "Meshes", says what is searched.
#pragma once

#include <string>
#include <vector>

namespace trackbench {

// The folders package:// URIs are looked for in, in order: the scenario's robot.package_path,
// then TRACKBENCH_PACKAGE_PATH, then ROS_PACKAGE_PATH (as ROS 1 reads it).
struct PackagePath {
  struct Entry {
    std::string dir;   // absolute
    std::string from;  // "robot.package_path", "TRACKBENCH_PACKAGE_PATH", "ROS_PACKAGE_PATH"
  };
  std::vector<Entry> entries;
};

// Bounds of the search below one entry: how many folder levels, and how many folders in all (so
// that an entry such as / is refused in milliseconds instead of walking the disk).
inline constexpr int kMaxPackageSearchDepth = 3;
inline constexpr int kMaxPackageSearchFolders = 2000;

// `scenario_dirs` first (already absolute), then the colon-separated lists of the two variables
// (null or empty: none; relative entries are relative to the working folder; empty entries are
// skipped).
PackagePath package_path_from(const std::vector<std::string>& scenario_dirs, const char* trackbench_package_path,
                              const char* ros_package_path);
// The same with the two variables read from the environment.
PackagePath package_path_from_environment(const std::vector<std::string>& scenario_dirs);

// The folder of package NAME: in each entry in order, the first of
// 1. ENTRY/NAME, a folder of that name;
// 2. ENTRY itself, when its package.xml's <name> is NAME;
// 3. a folder below ENTRY (breadth first, kMaxPackageSearchDepth levels, names in sorted order,
//    hidden folders and the inside of packages skipped) whose package.xml's <name> is NAME.
// Empty when no entry has it.
std::string find_package(const std::string& name, const PackagePath& path);

// The absolute path a URI or file name of a URDF stands for (not checked to exist). Throws
// ConfigError with the reason alone (an unknown scheme, a package:// path that leads out of its
// package, a package not found and every folder looked in) for the URDF loader to put after the
// element.
std::string resolve_uri(const std::string& uri, const std::string& urdf_dir, const PackagePath& path);

}  // namespace trackbench
