#include "apps/experiment_command.h"

#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <filesystem>

#include "apps/plot_command.h"
#include "core/error.h"
#include "experiments/runner.h"
#include "sim/install_paths.h"

namespace fs = std::filesystem;

namespace trackbench {

namespace {

// "I/N" exactly: decimal digits without sign, space or leading zero (0 itself excepted), so that
// a shard names one index and the script that made it is not silently read another way.
bool shard_number(const std::string& text, std::int64_t& out) {
  if (text.empty() || text.size() > 12 || (text.size() > 1 && text[0] == '0')) return false;
  out = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return false;
    out = out * 10 + (c - '0');
  }
  return true;
}

void parse_shard(const std::string& text, std::int64_t& shard, std::int64_t& shards) {
  const auto slash = text.find('/');
  const std::string shown = ConfigError::one_line(text);
  if (slash == std::string::npos || !shard_number(text.substr(0, slash), shard) ||
      !shard_number(text.substr(slash + 1), shards))
    throw ConfigError("--shard '" + shown + "': expected I/N in plain decimal digits, e.g. --shard 0/4");
  if (shards < 1 || shard >= shards)
    throw ConfigError("--shard '" + shown + "': expected I/N with 0 <= I < N, got I = " + std::to_string(shard) +
                      ", N = " + std::to_string(shards));
}

}  // namespace

static std::string experiment_stats_script() { return installed_file("scripts/experiment_stats.py"); }

// What stats_and_report() will run, asked for before any cell runs (plot_command.h).
static void check_scripts(bool stats, bool report) {
  if (stats) experiment_stats_script();
  if (stats && report) report_script();
}

int run_experiment_stats(const std::string& dir, bool quiet) {
  const std::string script = experiment_stats_script();
  if (!fs::exists(kDebianPython) || run_process({kDebianPython, "-c", "import numpy, scipy, matplotlib"}) != 0) {
    std::fprintf(stderr, "trackbench: the statistics need numpy, scipy and matplotlib for %s: apt-get install "
                         "python3-numpy python3-scipy python3-matplotlib (scripts/setup does it); trials.csv is "
                         "complete\n", kDebianPython);
    return 3;
  }
  std::vector<std::string> argv = {kDebianPython, script, dir};
  if (quiet) argv.push_back("--quiet");
  return run_process(argv);
}

// The statistics, then report.html from them (a missing jinja2 is said, the experiment stands).
static int stats_and_report(const std::string& dir, bool quiet, bool report) {
  const int rc = run_experiment_stats(dir, quiet);
  if (rc == 0 && report && run_report(dir) != 0)
    std::fprintf(stderr, "trackbench experiment: the statistics are complete; report.html failed (see above)\n");
  return rc;
}

int run_experiment_command(const std::string& path, const std::vector<Override>& overrides, std::string out_dir,
                           int jobs, const std::string& shard, bool quiet, bool stats, const std::atomic<bool>* stop,
                           const std::atomic<int>* stop_signal, bool report) {
  const experiments::ExperimentSpec spec = experiments::load_experiment(path, overrides);
  check_scripts(stats, report);
  experiments::RunnerOptions options;
  if (!shard.empty()) parse_shard(shard, options.shard, options.shards);
  if (out_dir.empty()) out_dir = (fs::path("runs") / (fs::path(path).stem().string() + "_experiment")).string();
  options.out_dir = out_dir;
  options.jobs = jobs;
  options.overrides = overrides;
  options.progress = !quiet;
  options.stop = stop;
  const experiments::RunnerResult r = experiments::run_experiment(spec, options);
  if (r.interrupted) {
    // 128 + the signal's number, as `run` and a shell say it (SIGINT when none is known).
    const int signal_number = stop_signal && stop_signal->load() > 0 ? stop_signal->load() : SIGINT;
    std::fprintf(stderr, "trackbench experiment: interrupted (%s); %lld cells done in %s, the same command resumes\n",
                 sigabbrev_np(signal_number) ? (std::string("SIG") + sigabbrev_np(signal_number)).c_str() : "a signal",
                 static_cast<long long>(r.cells_resumed + r.cells_run), out_dir.c_str());
    return 128 + signal_number;
  }
  if (!quiet)
    std::fprintf(stderr, "trackbench experiment: %lld cells in %s (%lld run now, %lld already there), %lld runs not completed\n",
                 static_cast<long long>(r.cells_in_shard), out_dir.c_str(), static_cast<long long>(r.cells_run),
                 static_cast<long long>(r.cells_resumed), static_cast<long long>(r.runs_failed));
  if (!r.complete) {
    if (!quiet)
      std::fprintf(stderr, "trackbench experiment: shard %s done; combine the shards with `trackbench merge DIR... --out DIR`\n",
                   shard.c_str());
    return 0;
  }
  return stats ? stats_and_report(out_dir, quiet, report) : 0;
}

int run_merge_command(const std::vector<std::string>& dirs, const std::string& out_dir, bool quiet, bool stats,
                      bool report) {
  check_scripts(stats, report);
  experiments::merge_experiment(dirs, out_dir);
  if (!quiet) std::fprintf(stderr, "trackbench merge: %zu folders into %s\n", dirs.size(), out_dir.c_str());
  return stats ? stats_and_report(out_dir, quiet, report) : 0;
}

}  // namespace trackbench
