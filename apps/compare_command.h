#pragma once

#include <string>
#include <vector>

#include "sim/scenario.h"

namespace trackbench {
// Runs every run of the given scenario files (a file's compare: list, or its one run), `jobs` at
// a time, into out_dir/<name>/, and writes comparison.csv, comparison.md and comparison.json.
// Returns the exit code.
int run_compare(const std::vector<std::string>& scenario_paths, const std::vector<Override>& overrides,
                const std::string& out_dir, int jobs, bool quiet);
}  // namespace trackbench
