#include "experiments/runner.h"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "experiments/cell_file.h"
#include "sim/output_path.h"
#include "sim/run.h"

namespace fs = std::filesystem;

namespace trackbench::experiments {

namespace {

std::string cell_name(std::int64_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "c%08lld", static_cast<long long>(index));
  return buf;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// What identifies the experiment, and the columns of trials.csv: every shard writes the same.
struct Layout {
  std::vector<std::string> entries;  // the runs of each cell (compare entries)
  std::vector<std::string> columns;
  std::string json;
  std::uint64_t id = 0;  // experiment_id(json): what every cell file names as its experiment
  std::int64_t trials = 1;
  std::uint64_t seed = 1;

  // What the file of cell `index` must hold: this experiment's id, its index, one row per entry
  // beginning with the cell's own coordinates, every row as wide as trials.csv.
  CellExpectation expect(std::int64_t index) const {
    CellExpectation e{id, index, columns.size(), {}};
    const std::int64_t trial = index % trials;
    for (const auto& entry : entries)
      e.row_keys.push_back({std::to_string(index), std::to_string(index / trials), std::to_string(trial),
                            std::to_string(trial_seed(seed, trial)), entry});
    return e;
  }
};

Layout make_layout(const ExperimentSpec& spec, const RunnerOptions& options, const ComparePlan& first) {
  Layout l;
  for (const auto& r : first.runs) l.entries.push_back(r.name);
  l.columns = {"cell", "grid_point", "trial", "seed", "entry"};
  for (const auto& axis : spec.grid) l.columns.push_back(axis.key);
  for (const auto& d : spec.draws) l.columns.push_back(d.key);
  l.columns.push_back("status");
  for (const auto& m : experiment_metric_names()) l.columns.push_back(m);

  std::ostringstream j;
  j << "{\n  \"scenario\": " << json_string(fs::weakly_canonical(spec.scenario_path).string()) << ",\n";
  j << "  \"overrides\": [";
  for (std::size_t i = 0; i < options.overrides.size(); ++i)
    j << (i ? ", " : "") << json_string(options.overrides[i].path + "=" + options.overrides[i].value);
  j << "],\n  \"seed\": " << spec.seed << ",\n  \"trials\": " << spec.trials << ",\n  \"grid_points\": " << spec.grid_points()
    << ",\n  \"cells\": " << spec.cells() << ",\n  \"keep_logs\": \"" << to_string(spec.keep_logs) << "\",\n  \"grid\": {";
  for (std::size_t i = 0; i < spec.grid.size(); ++i) {
    j << (i ? ", " : "") << json_string(spec.grid[i].key) << ": [";
    for (std::size_t k = 0; k < spec.grid[i].yaml.size(); ++k) j << (k ? ", " : "") << json_string(spec.grid[i].yaml[k]);
    j << "]";
  }
  j << "},\n  \"draws\": {";
  for (std::size_t i = 0; i < spec.draws.size(); ++i) {
    const Draw& d = spec.draws[i];
    j << (i ? ", " : "") << json_string(d.key) << ": {\"dist\": \"" << to_string(d.dist) << "\"";
    if (d.dist == Draw::Dist::kChoice) {
      j << ", \"values\": [";
      for (std::size_t k = 0; k < d.choice_yaml.size(); ++k) j << (k ? ", " : "") << json_string(d.choice_yaml[k]);
      j << "]";
    } else if (d.dist == Draw::Dist::kNormal || d.dist == Draw::Dist::kTruncatedNormal) {
      j << ", \"mean\": " << number_to_text(d.mean) << ", \"std\": " << number_to_text(d.std);
    }
    if (d.dist == Draw::Dist::kUniform || d.dist == Draw::Dist::kLogUniform || d.dist == Draw::Dist::kTruncatedNormal)
      j << ", \"low\": " << number_to_text(d.low) << ", \"high\": " << number_to_text(d.high);
    j << "}";
  }
  j << "},\n  \"entries\": [";
  for (std::size_t i = 0; i < l.entries.size(); ++i) j << (i ? ", " : "") << json_string(l.entries[i]);
  j << "],\n  \"varied\": [";
  std::size_t n = 0;
  for (const auto& axis : spec.grid) j << (n++ ? ", " : "") << json_string(axis.key);
  for (const auto& d : spec.draws) j << (n++ ? ", " : "") << json_string(d.key);
  j << "],\n  \"columns\": [";
  for (std::size_t i = 0; i < l.columns.size(); ++i) j << (i ? ", " : "") << json_string(l.columns[i]);
  // How each metric column is compared (docs/outputs.md): the statistics take it from here.
  j << "],\n  \"metrics\": [";
  std::size_t written = 0;
  for (const auto& m : experiment_metric_names()) {
    const MetricInfo* info = find_metric_info(m);
    const auto kind = info ? info->kind : MetricInfo::Kind::kDescribed;
    const auto given = spec.min_effect.find(m);
    const double effect = given != spec.min_effect.end() ? given->second : info ? info->min_effect : std::numeric_limits<double>::quiet_NaN();
    j << (written++ ? ",\n    " : "\n    ") << "{\"name\": " << json_string(m) << ", \"unit\": "
      << json_string(info ? info->unit : "") << ", \"kind\": \""
      << (kind == MetricInfo::Kind::kLowerBetter    ? "lower"
          : kind == MetricInfo::Kind::kCensored     ? "censored"
          : kind == MetricInfo::Kind::kHigherBetter ? "higher"
                                                    : "described")
      << "\", \"min_effect\": " << number_to_text(effect) << "}";
  }
  j << "]\n}\n";
  l.json = j.str();
  l.id = experiment_id(l.json);
  l.trials = spec.trials;
  l.seed = spec.seed;
  return l;
}

std::string header_line(const std::vector<std::string>& columns) {
  std::string line;
  for (std::size_t i = 0; i < columns.size(); ++i) line += (i ? "," : "") + csv_field(columns[i]);
  return line + "\n";
}

// The rows of one cell: one per run, the metrics by name (empty when a run has no such metric).
std::string cell_rows(const Cell& cell, const std::vector<std::string>& entries, const std::vector<std::string>& statuses,
                      const std::vector<MetricList>& metrics) {
  std::string out;
  for (std::size_t e = 0; e < entries.size(); ++e) {
    out += std::to_string(cell.index) + "," + std::to_string(cell.grid_point) + "," + std::to_string(cell.trial) + "," +
           std::to_string(cell.seed) + "," + csv_field(entries[e]);
    for (const auto& [key, value] : cell.values) out += "," + csv_field(value);
    out += "," + statuses[e];
    for (const auto& name : experiment_metric_names()) {
      out += ",";
      for (const auto& [k, v] : metrics[e])
        if (k == name) {
          if (std::isfinite(v)) out += number_to_text(v);  // a run that never settled: empty, not "null"
          break;
        }
    }
    out += "\n";
  }
  return out;
}

fs::path cell_path(const fs::path& dir, std::int64_t index) { return dir / "cells" / (cell_name(index) + ".csv"); }

// trials.csv from the cells in the folder, once all are there and each is the cell it claims to
// be, whole (the rows alone: the trailers stay in the cell files). One cell in memory at a time.
// Returns false when a cell is missing; throws ConfigError naming a cell that fails its check.
bool assemble_trials(const fs::path& dir, std::int64_t cells, const Layout& layout) {
  std::error_code ec;
  for (std::int64_t i = 0; i < cells; ++i)
    if (!fs::is_regular_file(cell_path(dir, i), ec)) return false;
  AtomicFile trials(dir.string(), "trials.csv");
  trials.stream() << header_line(layout.columns);
  for (std::int64_t i = 0; i < cells; ++i) {
    const CellCheck check = check_cell_file(cell_path(dir, i), layout.expect(i));
    if (!check.rows) throw ConfigError(cell_path(dir, i).string() + ": " + check.why);
    trials.stream() << *check.rows;
  }
  trials.commit();
  return true;
}

// experiment.json of a folder, if any: the folder may only be resumed by the same experiment.
void claim_folder(const fs::path& dir, const std::string& json) {
  std::error_code ec;
  const fs::path file = dir / "experiment.json";
  if (fs::exists(file, ec) && read_file(file) != json)
    throw ConfigError("--out " + dir.string() + ": holds the results of another experiment (its experiment.json "
                                                "differs); choose another folder or remove it");
  fs::create_directories(dir / "cells");
  write_file_atomically(dir.string(), "experiment.json", json);
}

class Progress {
 public:
  Progress(bool enabled, std::int64_t total) : enabled_(enabled), tty_(isatty(STDERR_FILENO)), total_(total) {}
  void update(std::int64_t done) {
    if (!enabled_ || total_ == 0) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const int pct = static_cast<int>(100 * done / total_);
    if (tty_ ? elapsed - last_ < 0.2 && done < total_ : pct / 10 == last_pct_ / 10 && done < total_) return;
    last_ = elapsed;
    last_pct_ = pct;
    const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : 0.0;
    std::fprintf(stderr, "%s[%3d%%] %lld / %lld cells, %.1f cells/s, %.0f s left%s", tty_ ? "\r" : "", pct,
                 static_cast<long long>(done), static_cast<long long>(total_), rate, eta, tty_ ? "   " : "\n");
    if (tty_ && done == total_) std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_, tty_;
  std::int64_t total_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double last_ = -1.0;
  int last_pct_ = -10;
};

std::vector<Override> overrides_of(const RunnerOptions& options, const Cell& cell) {
  std::vector<Override> all = options.overrides;
  all.insert(all.end(), cell.overrides.begin(), cell.overrides.end());
  return all;
}

}  // namespace

std::vector<std::string> experiment_metric_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& [k, v] : MetricsAccumulator(1.0, 1.0).tracking()) out.push_back(k);
    for (const char* k : {"final_x_m", "final_y_m", "final_theta_rad", "sim_time_s", "control_ticks", "physics_steps"})
      out.emplace_back(k);
    return out;
  }();
  return names;
}

RunnerResult run_experiment(const ExperimentSpec& spec, const RunnerOptions& options) {
  if (options.shards < 1 || options.shard < 0 || options.shard >= options.shards)
    throw ConfigError("--shard " + std::to_string(options.shard) + "/" + std::to_string(options.shards) +
                      ": expected I/N with 0 <= I < N");
  // Everything is checked on the first cell before anything is written.
  const ComparePlan first = load_compare(spec.scenario_path, overrides_of(options, make_cell(spec, 0)));
  const Layout layout = make_layout(spec, options, first);
  const fs::path dir(options.out_dir);
  // The deepest folders it may write, checked before anything is: a kept run's, else the cells'.
  for (const auto& run : first.runs) {
    const fs::path deepest = spec.keep_logs == KeepLogs::kNone ? dir / "cells" : dir / "runs" / cell_name(0) / run.name;
    if (const std::string bad = output_folder_problem(deepest.string()); !bad.empty())
      throw ConfigError("--out " + options.out_dir + ": " + deepest.string() + ": " + bad);
  }
  RunnerResult result;
  result.lock = std::make_unique<FolderLock>(options.out_dir);
  claim_folder(dir, layout.json);

  result.cells_total = spec.cells();
  std::vector<std::int64_t> todo;
  std::error_code ec;
  for (std::int64_t i = options.shard; i < spec.cells(); i += options.shards) {
    ++result.cells_in_shard;
    if (!fs::is_regular_file(cell_path(dir, i), ec)) {
      todo.push_back(i);
      continue;
    }
    // A cell is kept only when it proves to be this experiment's, this index's, and whole.
    const CellCheck check = check_cell_file(cell_path(dir, i), layout.expect(i));
    if (check.rows) {
      ++result.cells_resumed;
      continue;
    }
    std::fprintf(stderr, "trackbench experiment: %s: %s; running the cell again\n", cell_path(dir, i).c_str(),
                 check.why.c_str());
    ++result.cells_rejected;
    todo.push_back(i);
  }

  std::atomic<std::size_t> next{0};
  std::atomic<std::int64_t> done{0}, failed{0};
  std::atomic<bool> interrupted{false};
  std::mutex error_mutex, progress_mutex;
  std::string error;
  Progress progress(options.progress, static_cast<std::int64_t>(todo.size()));
  const auto stopped = [&] { return interrupted.load() || (options.stop && options.stop->load()); };

  const auto run_cell = [&](std::int64_t index) {
    const Cell cell = make_cell(spec, index);
    std::vector<std::string> statuses(layout.entries.size(), "invalid");
    std::vector<MetricList> metrics(layout.entries.size());
    ComparePlan plan;
    try {
      plan = load_compare(spec.scenario_path, overrides_of(options, cell));
    } catch (const ConfigError&) {
      // A draw outside what a run accepts (e.g. a gain that breaks a stability rule): the cell is
      // a result ("invalid"), not the end of the experiment. The first cell was valid.
      plan.runs.clear();
    }
    if (!plan.runs.empty() && plan.runs.size() != layout.entries.size())
      throw std::runtime_error("cell " + std::to_string(index) + " has another number of runs than cell 0");
    for (std::size_t e = 0; e < plan.runs.size(); ++e) {
      const fs::path run_dir = dir / "runs" / cell_name(index) / plan.runs[e].name;
      RunOptions run_options;
      run_options.stop = options.stop;
      if (spec.keep_logs == KeepLogs::kAll) run_options.out_dir = run_dir.string();
      RunResult r = run_scenario(plan.runs[e], run_options);
      if (r.status == "interrupted") return false;
      // A failed run is repeated with its outputs when they are wanted: runs are deterministic.
      if (r.status != "completed" && spec.keep_logs == KeepLogs::kFailed) {
        run_options.out_dir = run_dir.string();
        r = run_scenario(plan.runs[e], run_options);
        if (r.status == "interrupted") return false;
      }
      if (r.status != "completed") ++failed;
      statuses[e] = r.status;
      metrics[e] = std::move(r.metrics);
    }
    if (plan.runs.empty()) failed += static_cast<std::int64_t>(layout.entries.size());
    write_file_atomically((dir / "cells").string(), cell_name(index) + ".csv",
                          cell_file_text(cell_rows(cell, layout.entries, statuses, metrics), layout.id, index));
    return true;
  };

  const auto worker = [&] {
    for (std::size_t k = next++; k < todo.size() && !stopped(); k = next++) {
      try {
        if (!run_cell(todo[k])) {
          interrupted = true;
          return;
        }
      } catch (const std::exception& e) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (error.empty()) error = "cell " + std::to_string(todo[k]) + ": " + e.what();
        interrupted = true;
        return;
      }
      const std::int64_t n = ++done;
      const std::lock_guard<std::mutex> lock(progress_mutex);
      progress.update(n);
    }
  };
  const int n_threads = std::max(1, std::min<int>(options.jobs, static_cast<int>(std::max<std::size_t>(1, todo.size()))));
  std::vector<std::thread> pool;
  for (int t = 0; t < n_threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (!error.empty()) throw std::runtime_error(error);

  result.cells_run = done.load();
  result.runs_failed = failed.load();
  result.interrupted = stopped() && result.cells_run < static_cast<std::int64_t>(todo.size());
  if (result.interrupted) return result;
  try {
    result.complete = assemble_trials(dir, spec.cells(), layout);
  } catch (const ConfigError& e) {
    // Only another shard's cell can fail here (this shard's were checked or run above): this
    // shard is done, the experiment is not whole until that shard runs again.
    std::fprintf(stderr, "trackbench experiment: %s; another shard's cell: trials.csv is not written until that shard "
                         "runs again\n", e.what());
  }
  return result;
}

void merge_experiment(const std::vector<std::string>& shard_dirs, const std::string& out_dir) {
  if (shard_dirs.empty()) throw ConfigError("merge: no shard folders given");
  std::string json;
  for (const auto& d : shard_dirs) {
    std::error_code ec;
    const fs::path file = fs::path(d) / "experiment.json";
    if (!fs::is_regular_file(file, ec)) throw ConfigError(d + ": not an experiment folder (no experiment.json)");
    const std::string j = read_file(file);
    if (json.empty()) json = j;
    else if (j != json)
      throw ConfigError(d + ": experiment.json differs from " + shard_dirs.front() + "'s: the folders hold different experiments");
  }
  YAML::Node meta;
  try {
    meta = YAML::Load(json);  // JSON is YAML
  } catch (const YAML::Exception& e) {
    throw ConfigError(shard_dirs.front() + "/experiment.json: unreadable: " + e.what());
  }
  Layout layout;
  std::int64_t cells = 0;
  try {
    cells = meta["cells"].as<std::int64_t>();
    layout.trials = meta["trials"].as<std::int64_t>();
    layout.seed = meta["seed"].as<std::uint64_t>();
    for (const auto& c : meta["columns"]) layout.columns.push_back(c.as<std::string>());
    for (const auto& e : meta["entries"]) layout.entries.push_back(e.as<std::string>());
  } catch (const YAML::Exception& e) {
    throw ConfigError(shard_dirs.front() + "/experiment.json: unreadable: " + e.what());
  }
  if (layout.trials < 1) throw ConfigError(shard_dirs.front() + "/experiment.json: unreadable: trials < 1");
  layout.json = json;
  layout.id = experiment_id(json);

  // Every cell is checked before anything is written: a refused merge leaves no folder behind
  // (or, merging into an existing one, changes nothing in it).
  std::vector<fs::path> source(static_cast<std::size_t>(cells));
  std::int64_t missing = 0;
  std::string first_missing;
  for (std::int64_t i = 0; i < cells; ++i) {
    const std::string name = cell_name(i) + ".csv";
    std::string found;
    bool have = false;
    for (const auto& d : shard_dirs) {
      std::error_code ec;
      const fs::path p = fs::path(d) / "cells" / name;
      if (!fs::is_regular_file(p, ec)) continue;
      // Only a cell that proves to be this experiment's, this index's, and whole is merged.
      if (const CellCheck check = check_cell_file(p, layout.expect(i)); !check.rows)
        throw ConfigError("merge: " + p.string() + ": " + check.why + "; rerun its shard (a rerun runs it again)");
      const std::string text = read_file(p);
      if (have && text != found) throw ConfigError(p.string() + ": differs from the same cell in another shard");
      found = text;
      have = true;
      source[static_cast<std::size_t>(i)] = p;
    }
    if (!have && missing++ == 0) first_missing = cell_name(i);
  }
  if (missing > 0)
    throw ConfigError("merge: " + std::to_string(missing) + " of " + std::to_string(cells) + " cells are in none of the folders (first: " +
                      first_missing + "); rerun the shards that hold them (a rerun resumes)");
  const fs::path out(out_dir);
  claim_folder(out, json);
  for (std::int64_t i = 0; i < cells; ++i) {
    const std::string name = cell_name(i) + ".csv";
    const std::string found = read_file(source[static_cast<std::size_t>(i)]);
    const fs::path target = out / "cells" / name;
    std::error_code ec;
    if (!fs::is_regular_file(target, ec) || read_file(target) != found)
      write_file_atomically((out / "cells").string(), name, found);
  }
  assemble_trials(out, cells, layout);
  // The kept run folders, if any.
  for (const auto& d : shard_dirs) {
    std::error_code ec;
    const fs::path runs = fs::path(d) / "runs";
    if (fs::is_directory(runs, ec) && fs::weakly_canonical(runs) != fs::weakly_canonical(out / "runs"))
      fs::copy(runs, out / "runs", fs::copy_options::recursive | fs::copy_options::skip_existing, ec);
  }
}

}  // namespace trackbench::experiments
