#include "apps/plot_command.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "sim/install_paths.h"

namespace fs = std::filesystem;

namespace trackbench {

int run_process(const std::vector<std::string>& argv) {
  const pid_t pid = fork();
  if (pid < 0) return 1;
  if (pid == 0) {
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

std::string plot_script() { return installed_file("scripts/plot.py"); }

std::string report_script() {
  installed_file("scripts/report.html.j2");
  return installed_file("scripts/report.py");
}

int run_plot(const std::vector<std::string>& dirs, const std::string& out_dir) {
  // Bad input before anything starts, so that it is exit code 2 with or without matplotlib.
  for (const auto& dir : dirs) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
      throw ConfigError(dir + ": no such folder (trackbench plot takes run folders or one comparison folder)");
  }
  const std::string script = plot_script();
  if (!fs::exists(kDebianPython) ||
      run_process({kDebianPython, "-c", "import matplotlib, numpy"}) != 0) {
    std::fprintf(stderr, "trackbench plot: needs matplotlib and numpy for %s: apt-get install python3-matplotlib "
                         "python3-numpy (scripts/setup does it)\n", kDebianPython);
    return 3;
  }
  std::vector<std::string> argv = {kDebianPython, script};
  argv.insert(argv.end(), dirs.begin(), dirs.end());
  if (!out_dir.empty()) {
    argv.push_back("--out");
    argv.push_back(out_dir);
  }
  return run_process(argv);
}

int run_report(const std::string& dir) {
  const std::string script = report_script();
  if (!fs::exists(kDebianPython) || run_process({kDebianPython, "-c", "import jinja2"}) != 0) {
    std::fprintf(stderr, "trackbench report: needs jinja2 for %s: apt-get install python3-jinja2 (scripts/setup "
                         "does it)\n", kDebianPython);
    return 3;
  }
  return run_process({kDebianPython, script, dir});
}

}  // namespace trackbench
