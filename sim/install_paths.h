// Where trackbench's own files are at run time: the data folder (models/, scenarios/, scripts/)
// and the Python package. Found from the binary that runs (the program, or the Python module),
// never from a path fixed when it was compiled, so that an installed copy works at any prefix and
// after the prefix is moved, and a build tree uses its own clone:
//   - $TRACKBENCH_DATA_DIR, when set, is the data folder;
//   - an installed binary finds the prefix's share/trackbench at a path relative to its own
//     folder (the install layout, given by CMake as relative paths);
//   - a binary of a build tree finds the marker file CMake writes at the build root
//     (trackbench-build-tree.txt, never installed) in a folder above its own, and the marker
//     names the source tree and the build tree's Python folder.
// A file that is missing there is an install fault: InstallError (exit code 1), naming the file
// and every place it was looked for.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace trackbench {

// The folder of the binary this code was linked into: the program's (/proc/self/exe), or the
// shared object's when it was loaded as one (the Python module, _trackbench*.so).
std::string binary_dir();
// True when that binary is the program rather than a shared object.
bool running_in_program();

// The build tree above binary_dir(), from its marker: the source tree and the Python folder
// (empty when the build has no Python module). Nothing for an installed binary.
struct BuildTree {
  std::string marker, source_dir, python_dir;
};
std::optional<BuildTree> find_build_tree();

// The data folder, or nothing; `looked` gets each place tried, in order, for the message.
std::optional<std::string> find_data_dir(std::vector<std::string>* looked = nullptr);
// The data folder; InstallError naming the places looked for when there is none.
std::string data_dir();
// A file of the data folder that trackbench itself runs or reads ("scripts/report.py"): its path,
// or InstallError naming the file and where it was looked for.
std::string installed_file(const std::string& relative);

// A file named on the command line: as given if it exists, else under the trackbench data folder
// (so `--model models/motor_paper.yaml` works from anywhere), else as given (to fail clearly).
std::string resolve_data_path(const std::string& path);

}  // namespace trackbench
