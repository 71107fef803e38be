// Experiments: many runs of one scenario file (each of its compare: entries) over a grid of key
// values and a Monte Carlo of random draws. Declared in the file's `experiment:` block:
//
//   experiment:
//     trials: 200            # Monte Carlo trials per grid point
//     seed: 7                # the draws of trial t depend on (seed, t, key) only
//     grid:                  # the cartesian product, in the order written
//       reference.period_s: [100, 200]
//       polar.controller.k_rho: {from: 0.1, to: 0.3, steps: 3}       # linear (or scale: log)
//     draws:                 # per trial, the same for every compare entry (common random numbers)
//       plant.track_scale: {dist: normal, mean: 1, std: 0.01}
//       plant.latency_ticks: {dist: choice, values: [0, 1, 2]}
//     keep_logs: failed      # per-run folders: none, failed or all
//
// A trial is a pure function of (scenario file, overrides, grid point, trial index): the cells
// (grid point x trial) can run in any order, on any number of cores or machines, and give the
// same bytes.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "sim/scenario.h"

namespace trackbench::experiments {

// One key of the grid and its values, each as trials.csv records it ("0.1", "[0, 40]", a string
// as written) and as the YAML text handed to the runs, emitted from the parsed node so that it
// parses back to that node (the string "null" is "\"null\"" there, a plain null "~").
struct GridAxis {
  std::string key;
  std::vector<std::string> values;
  std::vector<std::string> yaml;
  std::string where;  // "FILE:LINE" of the key, for messages
};

// One key drawn at random in every trial.
struct Draw {
  enum class Dist { kUniform, kNormal, kTruncatedNormal, kLogUniform, kChoice };
  std::string key;
  Dist dist = Dist::kUniform;
  double low = 0.0, high = 0.0;  // uniform, log-uniform, truncated normal bounds
  double mean = 0.0, std = 0.0;  // normal, truncated normal
  std::vector<std::string> choices;      // choice: the values, as recorded (as GridAxis::values)
  std::vector<std::string> choice_yaml;  // and as the runs parse them (as GridAxis::yaml)
  std::string where;
};

enum class KeepLogs { kNone, kFailed, kAll };

struct ExperimentSpec {
  std::string scenario_path;  // the file that holds the experiment: block
  std::int64_t trials = 1;
  std::uint64_t seed = 1;
  std::vector<GridAxis> grid;
  std::vector<Draw> draws;
  KeepLogs keep_logs = KeepLogs::kNone;
  // `min_effect:`: the smallest difference that matters, per metric, where it is not the metric
  // table's default (sim/metrics.h); the verdicts of the statistics read it from experiment.json.
  std::map<std::string, double> min_effect;

  std::int64_t grid_points() const;  // the product of the grid's sizes (1 without a grid)
  std::int64_t cells() const { return grid_points() * trials; }
};

// Reads and checks the experiment: block of a scenario file, with the overrides that address it
// (`--set experiment.trials=20`, `--set experiment.draws.plant.track_scale.std=0.02`; the others
// are the runs' and are ignored here). Errors are ConfigErrors of one line,
// "FILE:LINE: experiment.key: what is wrong".
ExperimentSpec load_experiment(const std::string& path, const std::vector<Override>& overrides = {});

// One cell of the experiment: grid point g, trial t.
struct Cell {
  std::int64_t index = 0;  // g * trials + t
  std::int64_t grid_point = 0;
  std::int64_t trial = 0;
  std::uint64_t seed = 0;  // the runs' scenario seed (sensor noise, faults): from (seed, trial)
  // Every varied key with its value as text, grid keys first: the columns of trials.csv.
  std::vector<std::pair<std::string, std::string>> values;
  // The same as overrides, after the user's own, labelled with the block's line.
  std::vector<Override> overrides;
};
Cell make_cell(const ExperimentSpec& spec, std::int64_t index);

// A stable hash of text (FNV-1a 64): of a key's name in the draws, of experiment.json for a cell.
std::uint64_t fnv1a64(const std::string& s);

// The seed of trial t, and the draw of one key in it: functions of their arguments only.
std::uint64_t trial_seed(std::uint64_t experiment_seed, std::int64_t trial);
double draw_number(const Draw& draw, std::uint64_t experiment_seed, std::int64_t trial);

const char* to_string(Draw::Dist dist);
const char* to_string(KeepLogs keep);

}  // namespace trackbench::experiments
