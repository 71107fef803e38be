// Running a scenario to its end and writing its outputs:
//   trajectory.csv         one row per control tick (columns in docs/outputs.md)
//   metrics.json           tracking metrics and run figures
//   scenario.resolved.yaml every key with its value, to repeat the run exactly
// Each file is written to a temporary name in the output folder and renamed when complete, so
// no half-written file is ever left under its real name (a crash leaves only a .tmp file).
#pragma once

#include <atomic>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "sim/metrics.h"
#include "sim/scenario.h"
#include "sim/simulation.h"

namespace trackbench {

struct RunOptions {
  std::string out_dir;         // empty: write no files (benchmarks, some tests)
  bool progress = false;       // a progress line on stderr
  bool quiet = false;          // no notices on stderr either (a HIL run's missed deadlines)
  bool log_trajectory = true;  // write trajectory.csv (also needs scenario.write_trajectory)
  const std::atomic<bool>* stop = nullptr;  // checked every tick; set by the SIGINT handler
  // Called after every tick (frames, HIL); must not change the simulation.
  std::function<void(const Simulation&, const TickRecord&)> on_tick;
};

struct RunResult {
  // "completed"; "interrupted" (stop flag: no outputs are left); "fault" (hardware in the loop:
  // the board could not be armed, or the watchdog latched and the run stopped at that tick; the
  // outputs up to that tick are written, with this status); "controller_error" (the controller
  // raised, returned the wrong type or a non-finite command), "non_finite" (the robot's state
  // went NaN or infinite), and "controller_timeout" (a plugin's or Python step past
  // control.step_timeout_s, plugins/guard.h): the run stops at that tick and the outputs hold the
  // ticks before it.
  std::string status;
  std::string message;  // one line when status is not "completed": what failed, and when
  MetricList metrics;  // tracking metrics, then final pose and run figures
  std::int64_t ticks = 0;
  double wall_time_s = 0.0;
};

RunResult run_scenario(const Scenario& scenario, const RunOptions& options);

// The header row of trajectory.csv.
const char* trajectory_csv_header();

// A file that appears under its name only when commit() is called: written to dir/.NAME.tmp and
// renamed; removed if never committed (an exception, an interrupted run).
class AtomicFile {
 public:
  AtomicFile(const std::string& dir, const std::string& name);  // throws std::runtime_error
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  std::ofstream& stream() { return out_; }
  void commit();

 private:
  std::filesystem::path final_, temp_;
  std::ofstream out_;
  bool committed_ = false;
};

// Removes from a run folder what an earlier run wrote there (trajectory.csv, metrics.json,
// scenario.resolved.yaml, trajectory.png, run.mp4, frames/frame_NNNNNN.png, the plots of
// `trackbench plot`, and their temporaries), so that the folder holds one run's outputs only.
// Every other file is the user's and is left alone (docs/outputs.md, "One run per folder").
void remove_earlier_run_outputs(const std::string& dir);

// Writes `content` to dir/name through a temporary file and a rename.
void write_file_atomically(const std::string& dir, const std::string& name, const std::string& content);

}  // namespace trackbench
