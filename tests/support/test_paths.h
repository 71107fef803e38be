// Where a test finds the source tree, the build tree and the programs built in it.
//
// Found at run time from the test binary's own path, not from compile definitions: a definition
// holding an absolute path makes every test object differ between two clones of the repository,
// so a compiler cache (scripts/setup installs ccache) could reuse none of them in a fresh clone.
#pragma once

#include <string>

namespace trackbench::testing {

// The build tree: the nearest folder at or above the running binary's folder that holds a
// CMakeCache.txt. Throws if there is none (a test binary copied out of its build tree).
const std::string& binary_dir();

// The source tree of that build (CMAKE_HOME_DIRECTORY in its CMakeCache.txt).
const std::string& source_dir();

// A file of the build tree, given relative to its root: built("apps/trackbench").
std::string built(const std::string& relative);

}  // namespace trackbench::testing
