#include "apps/plot_command.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "sim/scenario.h"

namespace fs = std::filesystem;

namespace trackbench {

namespace {
// Debian's matplotlib and numpy belong to /usr/bin/python3; a python3 earlier on PATH may lack them.
constexpr const char* kPython = "/usr/bin/python3";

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
}  // namespace

int run_plot(const std::vector<std::string>& dirs, const std::string& out_dir) {
  if (!fs::exists(kPython) ||
      run_process({kPython, "-c", "import matplotlib, numpy"}) != 0) {
    std::fprintf(stderr, "trackbench plot: needs matplotlib and numpy for %s: apt-get install python3-matplotlib "
                         "python3-numpy (scripts/setup does it)\n", kPython);
    return 3;
  }
  std::vector<std::string> argv = {kPython, (fs::path(data_dir()) / "scripts" / "plot.py").string()};
  argv.insert(argv.end(), dirs.begin(), dirs.end());
  if (!out_dir.empty()) {
    argv.push_back("--out");
    argv.push_back(out_dir);
  }
  return run_process(argv);
}

}  // namespace trackbench
