// `trackbench compare`: the same setup under several controllers, side by side. Runs are
// independent (each has its own Bullet world), so they may go in parallel; each run's results
// are bit-identical to running it alone (tests/sim/compare_test.cpp checks it).
#include "apps/compare_command.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "core/error.h"
#include "sim/output_path.h"
#include "sim/run.h"

namespace fs = std::filesystem;

namespace trackbench {

namespace {

std::string md_number(double v) {
  if (std::isnan(v)) return "n/a";  // e.g. settling_time_s of a run that never settled
  char buf[32];
  // A whole number (control_ticks) in full: "%.4g" wrote 100000 as 1e+05.
  if (v == std::trunc(v) && std::abs(v) < 1e15)
    std::snprintf(buf, sizeof buf, "%.0f", v);
  else
    std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// A CSV cell: empty for NaN (a run that never settled), as in trials.csv.
std::string csv_number(double v) { return std::isnan(v) ? std::string() : number_to_text(v); }


// "a, b and 3 more": the first differences of a setup, for one line.
std::string join_differences(const std::vector<std::string>& keys) {
  constexpr std::size_t kShown = 6;
  std::string out;
  for (std::size_t i = 0; i < keys.size() && i < kShown; ++i) out += (i ? "; " : "") + keys[i];
  if (keys.size() > kShown) out += "; and " + std::to_string(keys.size() - kShown) + " more";
  return out;
}

const double* find_metric(const MetricList& list, const std::string& key) {
  for (const auto& [k, v] : list)
    if (k == key) return &v;
  return nullptr;
}

}  // namespace

Sweep parse_sweep(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw ConfigError("--sweep " + text + ": expected key.path=value1,value2,...");
  Sweep sweep;
  sweep.key = text.substr(0, eq);
  std::string rest = text.substr(eq + 1);
  for (std::size_t start = 0;;) {
    const auto comma = rest.find(',', start);
    const std::string value = rest.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (value.empty()) throw ConfigError("--sweep " + text + ": empty value");
    sweep.values.push_back(value);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return sweep;
}

int run_compare(const std::vector<std::string>& scenario_paths, const std::vector<Override>& overrides,
                const std::string& out_dir, int jobs, bool quiet, const Sweep& sweep) {
  // Everything is loaded and validated before the first run starts or anything is written.
  std::vector<Scenario> runs;
  std::vector<std::string> base_names, sweep_values;  // per run, for sweep.csv
  std::vector<bool> in_sweep;                          // per run: the swept value reached it
  std::map<std::string, std::vector<std::pair<std::string, double>>> paper;
  std::map<std::string, std::vector<std::string>> paper_left_out;  // run -> the keys not the paper's
  std::string title_name, title_description;  // of the first file: comparison.json, plot titles
  const std::vector<std::string> sweep_list = sweep.key.empty() ? std::vector<std::string>{""} : sweep.values;
  for (const auto& path : scenario_paths) {
    for (std::size_t v = 0; v < sweep_list.size(); ++v) {
      const std::string& value = sweep_list[v];
      std::vector<Override> with_value = overrides;
      if (!sweep.key.empty()) with_value.push_back({sweep.key, value});
      ComparePlan plan = load_compare(path, with_value);
      if (title_name.empty()) title_name = plan.name;
      if (title_description.empty()) title_description = plan.description;
      for (std::size_t i = 0; i < plan.runs.size(); ++i) {
        Scenario& r = plan.runs[i];
        const auto& applied = plan.applied_overrides[i];
        // A sweep addressed to one run (`--sweep polar.controller.k_rho=...`) leaves the others
        // alone: they run once, under their own name, and are not rows of sweep.csv.
        const bool swept = !sweep.key.empty() &&
                           std::find(applied.begin(), applied.end(), with_value.size() - 1) != applied.end();
        if (!sweep.key.empty() && !swept && v > 0) continue;
        in_sweep.push_back(swept);
        base_names.push_back(r.name);
        sweep_values.push_back(swept ? value : "");
        if (swept) r.name += "@" + value;
        for (const auto& existing : runs)
          if (existing.name == r.name)
            throw ConfigError(path + ": run name '" + r.name + "' is used by another run of this comparison");
        runs.push_back(std::move(r));
      }
      // The paper's figures belong to the paper's setup, not to every value of a sweep, nor to a
      // run whose setup an override changed (that run is compared without them, and it is said).
      if (sweep.key.empty())
        for (auto& [k, val] : plan.paper_reference) {
          if (const auto d = plan.paper_setup_differences.find(k); d != plan.paper_setup_differences.end())
            paper_left_out[k] = d->second;
          else
            paper[k] = val;
        }
    }
  }
  if (!sweep.key.empty() && std::find(in_sweep.begin(), in_sweep.end(), true) == in_sweep.end())
    throw ConfigError("--sweep " + sweep.key + ": reaches no run");
  for (const auto& [run, keys] : paper_left_out)
    std::cerr << "trackbench compare: run '" << run << "': the paper's figures are left out, its setup is not the "
              << "paper's: " << join_differences(keys) << "\n";
  {
    // A warning is said once, however many runs (a sweep) it applies to.
    std::set<std::string> said;
    for (const auto& r : runs)
      for (const auto& n : r.notes)
        if (said.insert(n).second) std::cerr << "trackbench compare: " << n << "\n";
    for (const auto& r : runs)
      for (const auto& w : r.warnings)
        if (said.insert(w).second) std::cerr << "trackbench compare: warning: " << w << "\n";
  }

  for (const auto& r : runs)
    if (const std::string bad = output_folder_problem((fs::path(out_dir) / r.name).string()); !bad.empty())
      throw ConfigError("run '" + r.name.substr(0, 40) + "': output folder " + (fs::path(out_dir) / r.name).string() +
                        ": " + bad);

  std::vector<RunResult> results(runs.size());
  std::atomic<std::size_t> next{0};
  std::mutex print_mutex;
  std::vector<std::string> errors(runs.size());
  const auto worker = [&] {
    for (std::size_t i = next++; i < runs.size(); i = next++) {
      try {
        RunOptions options;
        options.out_dir = (fs::path(out_dir) / runs[i].name).string();
        options.quiet = quiet;
        results[i] = run_scenario(runs[i], options);
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
      if (!quiet) {
        const std::lock_guard<std::mutex> lock(print_mutex);
        const double* err = find_metric(results[i].metrics, "max_error_norm_m");
        std::fprintf(stderr, "[%zu/%zu] %s: %s\n", i + 1, runs.size(), runs[i].name.c_str(),
                     errors[i].empty() ? ("max error " + md_number(err ? *err : 0.0) + " m").c_str() : errors[i].c_str());
      }
    }
  };
  const int n_threads = std::max(1, std::min<int>(jobs, static_cast<int>(runs.size())));
  std::vector<std::thread> pool;
  for (int t = 0; t < n_threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (!errors[i].empty()) throw std::runtime_error("run '" + runs[i].name + "': " + errors[i]);
  // A run the HIL watchdog stopped is still compared (its figures are what happened), but said.
  bool any_fault = false, any_stopped = false;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (results[i].status == "completed") continue;
    (results[i].status == "fault" ? any_fault : any_stopped) = true;
    std::fprintf(stderr, "trackbench compare: run '%s' ended with status %s: %s\n", runs[i].name.c_str(),
                 results[i].status.c_str(), results[i].message.c_str());
  }

  // comparison.csv: one row per run, the metrics under their metrics.json names.
  const MetricList& first = results.front().metrics;
  std::string csv = "name";
  for (const auto& [k, v] : first) csv += "," + k;
  csv += "\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    csv += csv_field(runs[i].name);
    for (const auto& [k, v] : results[i].metrics) csv += "," + csv_number(v);
    csv += "\n";
  }
  write_file_atomically(out_dir, "comparison.csv", csv);

  // sweep.csv: the same metrics against the swept value, one row per run and value.
  if (!sweep.key.empty()) {
    std::string table = "name," + sweep.key;
    for (const auto& [k, v] : first) table += "," + k;
    table += "\n";
    for (std::size_t i = 0; i < runs.size(); ++i) {
      if (!in_sweep[i]) continue;
      table += csv_field(base_names[i]) + "," + csv_field(sweep_values[i]);
      for (const auto& [k, v] : results[i].metrics) table += "," + csv_number(v);
      table += "\n";
    }
    write_file_atomically(out_dir, "sweep.csv", table);
  }

  // comparison.json: the same, plus the paper's values, for the plot script.
  std::string json = "{\n  \"name\": " + json_string(title_name) + ",\n  \"description\": " +
                     json_string(title_description) + ",\n  \"runs\": [\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    json += "    {\"name\": " + json_string(runs[i].name) + ", \"dir\": " + json_string(runs[i].name) +
            ", \"controller\": " + json_string(runs[i].controller.choice) +
            ", \"inner_loop\": " + json_string(runs[i].inner_loop.choice) + ", \"metrics\": {";
    for (std::size_t m = 0; m < results[i].metrics.size(); ++m)
      json += (m ? ", " : "") + json_string(results[i].metrics[m].first) + ": " +
              number_to_text(results[i].metrics[m].second);
    json += std::string("}}") + (i + 1 < runs.size() ? "," : "") + "\n";
  }
  json += "  ]";
  if (!paper.empty()) {
    json += ",\n  \"paper_reference\": {";
    bool first_run = true;
    for (const auto& [name, values] : paper) {
      json += std::string(first_run ? "" : ", ") + json_string(name) + ": {";
      for (std::size_t m = 0; m < values.size(); ++m)
        json += (m ? ", " : "") + json_string(values[m].first) + ": " + number_to_text(values[m].second);
      json += "}";
      first_run = false;
    }
    json += "}";
  }
  if (!paper_left_out.empty()) {
    json += ",\n  \"paper_reference_left_out\": {";
    bool first_run = true;
    for (const auto& [name, keys] : paper_left_out) {
      json += std::string(first_run ? "" : ", ") + json_string(name) + ": [";
      for (std::size_t k = 0; k < keys.size(); ++k) json += (k ? ", " : "") + json_string(keys[k]);
      json += "]";
      first_run = false;
    }
    json += "}";
  }
  json += "\n}\n";
  write_file_atomically(out_dir, "comparison.json", json);

  // comparison.md: metrics down, runs across, the paper's value beside each run that has one.
  std::vector<std::string> columns;
  std::string md = "# Comparison\n\n| metric |";
  for (const auto& r : runs) {
    md += " " + r.name + " |";
    if (paper.count(r.name)) md += " " + r.name + " (paper) |";
  }
  md += "\n|---|";
  for (const auto& r : runs) md += paper.count(r.name) ? "---|---|" : "---|";
  md += "\n";
  for (const auto& [key, unused] : first) {
    (void)unused;
    md += "| " + key + " |";
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const double* v = find_metric(results[i].metrics, key);
      md += " " + (v ? md_number(*v) : std::string()) + " |";
      if (paper.count(runs[i].name)) {
        const double* p = find_metric(paper.at(runs[i].name), key);
        md += " " + (p ? md_number(*p) : std::string()) + " |";
      }
    }
    md += "\n";
  }
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (results[i].status != "completed")
      md += "\n**Run " + runs[i].name + " ended with status " + results[i].status + "**: " + results[i].message + "\n";
  md += "\nRuns (controller / inner loop): ";
  for (std::size_t i = 0; i < runs.size(); ++i)
    md += (i ? ", " : "") + runs[i].name + " = " + runs[i].controller.choice + " / " + runs[i].inner_loop.choice;
  md += ".\n";
  for (const auto& [run, keys] : paper_left_out)
    md += "\nThe paper's figures for " + run + " are left out: its setup is not the paper's (" +
          join_differences(keys) + ").\n";
  md += "\nThe tracking figures (max_error_norm_m, ...) are over the tracking window, t from window_start_s "
        "to window_end_s (the approach from the start pose left out); their run_* twins over the whole run. "
        "axis_max_norm_m is hypot(max_abs_ex_m, max_abs_ey_m), the reading of the paper's Table I \"max norm of "
        "error vector\"; max_error_norm_m is the true maximum over time of the error norm. Every metric: "
        "docs/outputs.md.\n";
  write_file_atomically(out_dir, "comparison.md", md);
  if (!quiet) std::printf("%s\nresults in %s\n", md.c_str(), out_dir.c_str());
  return any_stopped ? 4 : any_fault ? 3 : 0;
}

}  // namespace trackbench
