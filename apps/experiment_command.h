#pragma once

#include <atomic>
#include <string>
#include <vector>

#include "sim/scenario.h"

namespace trackbench {
// `trackbench experiment FILE`: runs the experiment: block of a scenario file into out_dir
// (experiments/runner.h says what the folder holds), then the statistics and plots
// (scripts/experiment_stats.py: summary, paired comparison, sensitivity). `shard` is "" or
// "I/N". Returns the exit code.
int run_experiment_command(const std::string& path, const std::vector<Override>& overrides, std::string out_dir,
                           int jobs, const std::string& shard, bool quiet, bool stats, const std::atomic<bool>* stop,
                           const std::atomic<int>* stop_signal = nullptr, bool report = true);

// `trackbench merge DIR... --out DIR`: shard folders into one, then the statistics.
// report: then report.html (scripts/report.py) when the statistics succeeded.
int run_merge_command(const std::vector<std::string>& dirs, const std::string& out_dir, bool quiet, bool stats,
                      bool report = true);

// Runs scripts/experiment_stats.py on an experiment folder holding trials.csv.
int run_experiment_stats(const std::string& dir, bool quiet);
}  // namespace trackbench
