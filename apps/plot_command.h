#pragma once

#include <string>
#include <vector>

namespace trackbench {
// Runs scripts/plot.py (matplotlib, with /usr/bin/python3) on run or comparison folders.
// Returns its exit code; prints what to install when matplotlib is missing (exit code 3).
int run_plot(const std::vector<std::string>& dirs, const std::string& out_dir);
}  // namespace trackbench
