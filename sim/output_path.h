// Whether a folder can hold a run's files, judged before anything is written: a compare whose
// second run's path was too long used to fail ("File name too long") after the first was written.
#pragma once

#include <string>

namespace trackbench {

// "" when every file a run writes in `dir` has a path the system takes; else why not: a component
// of more than 255 bytes (NAME_MAX), or a path to the longest file name a run writes
// (.scenario.resolved.yaml.tmp) of PATH_MAX (4096) bytes or more. `dir` need not exist.
std::string output_folder_problem(const std::string& dir);

}  // namespace trackbench
