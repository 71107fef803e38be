// Running an experiment's cells, in parallel, resumable, sharded; merging shards.
//
// An output folder holds:
//   experiment.json     what was run: the spec, the runs, the columns (the same for every shard)
//   cells/cNNNNNNNN.csv the rows of one cell (one per compare entry) and a trailer naming the
//                       experiment, the cell, its row count and checksum (experiments/cell_file.h),
//                       written when the cell is done, through a temporary name: a rerun keeps the
//                       cells that pass their check and runs the others again
//   trials.csv          every cell's rows in cell order, once all cells are in the folder
//   runs/cNNNNNNNN/ENTRY/ the run folders kept (experiment.keep_logs)
// trials.csv is a function of the experiment alone: the same bytes for any number of workers,
// any split into shards, and any number of interruptions.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "experiments/experiment.h"
#include "experiments/folder_lock.h"

namespace trackbench::experiments {

struct RunnerOptions {
  std::string out_dir;
  int jobs = 1;                     // worker threads
  std::int64_t shard = 0, shards = 1;  // this process runs the cells with index % shards == shard
  std::vector<Override> overrides;  // the user's --set, applied before each cell's values
  bool progress = false;            // a progress line on stderr
  const std::atomic<bool>* stop = nullptr;
};

struct RunnerResult {
  std::int64_t cells_total = 0;    // in the whole experiment
  std::int64_t cells_in_shard = 0;
  std::int64_t cells_resumed = 0;  // already in the folder
  std::int64_t cells_rejected = 0; // in the folder but failing their check: run again (one line each on stderr)
  std::int64_t cells_run = 0;
  std::int64_t runs_failed = 0;    // status other than completed, among the cells run now
  bool interrupted = false;
  bool complete = false;           // every cell of the experiment is in the folder: trials.csv written
  // The folder's lock, still held: the caller keeps it while the statistics write beside trials.csv.
  std::unique_ptr<FolderLock> lock;
};

// Validates the experiment (its first cell is loaded: a key no run can take fails here, before
// anything is written), locks the folder (another process holding it: ConfigError naming its pid
// and host), then runs the shard's missing cells.
RunnerResult run_experiment(const ExperimentSpec& spec, const RunnerOptions& options);

// Combines shard folders of one experiment into out_dir (cells copied, trials.csv written).
// Throws ConfigError when they are of different experiments, cells are missing, or a cell file
// fails its check (the message names the file and why).
void merge_experiment(const std::vector<std::string>& shard_dirs, const std::string& out_dir);

// The metrics trials.csv keeps: everything a run reports but its wall-clock figures.
std::vector<std::string> experiment_metric_names();

}  // namespace trackbench::experiments
