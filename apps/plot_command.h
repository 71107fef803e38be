#pragma once

#include <string>
#include <vector>

namespace trackbench {
// Debian's interpreter: its python3-numpy, -scipy and -matplotlib belong to it; a python3 earlier
// on PATH (pyenv) may lack them.
inline constexpr const char* kDebianPython = "/usr/bin/python3";

// Runs argv[0] (a path) with its arguments and waits: its exit code, 127 if it cannot start, 1 if
// it did not exit normally.
int run_process(const std::vector<std::string>& argv);

// The scripts of the data folder that these commands run (sim/install_paths.h): their paths, or
// InstallError (exit code 1) naming the missing file and where it was looked for. A comparison or
// an experiment asks before it starts: a broken installation fails at once, not after the runs.
std::string plot_script();
std::string report_script();  // scripts/report.py, with the template it reads beside it

// Runs scripts/plot.py (matplotlib, with /usr/bin/python3) on run or comparison folders.
// Returns its exit code (2 for a folder that is not a run's); prints what to install when
// matplotlib is missing (exit code 3). Throws ConfigError for a folder that does not exist.
int run_plot(const std::vector<std::string>& dirs, const std::string& out_dir);

// Runs scripts/report.py (jinja2, with /usr/bin/python3): DIR/report.html of a comparison or
// experiment folder. Returns its exit code; prints what to install when jinja2 is missing (3).
int run_report(const std::string& dir);
}  // namespace trackbench
