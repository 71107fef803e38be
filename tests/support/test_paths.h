// Where a test finds the source tree, the build tree and the programs built in it.
//
// Found at run time from the test binary's own path, not from compile definitions: a definition
// holding an absolute path makes every test object differ between two clones of the repository,
// so a compiler cache (scripts/setup installs ccache) could reuse none of them in a fresh clone.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

namespace trackbench::testing {

// The build tree: the nearest folder at or above the running binary's folder that holds a
// CMakeCache.txt. Throws if there is none (a test binary copied out of its build tree).
const std::string& binary_dir();

// The source tree of that build (CMAKE_HOME_DIRECTORY in its CMakeCache.txt).
const std::string& source_dir();

// A file of the build tree, given relative to its root: built("apps/trackbench").
std::string built(const std::string& relative);

// An empty folder of the build tree for one test's outputs: <build>/<area>/scratch/<name>, removed
// first if an earlier run left it.
std::filesystem::path scratch_dir(const std::string& area, const std::string& name);

// The source tree, and its scenarios/ folder with a trailing slash, for tests that name files in
// them. One definition each (a test file's own copy would collide with another's in a unity unit).
inline const std::string kSource = source_dir();
inline const std::string kScenarios = source_dir() + "/scenarios/";

// How many lines a text has (its newline characters).
std::size_t count_lines(const std::string& text);

}  // namespace trackbench::testing
