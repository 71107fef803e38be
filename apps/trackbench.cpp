// trackbench: run scenarios of a differential-drive robot in a Bullet world.
//
// Exit codes (docs/outputs.md):
//   0   success
//   1   internal error (a bug or an I/O failure: the message says which)
//   2   bad input: a scenario, URDF or model file, or a command-line argument (one line names
//       the file, line and key); nothing has been written
//   3   hardware in the loop: the board could not be armed, or the link watchdog stopped the
//       run (the message says which; outputs are written unless the arm failed)
//   4   the run stopped early: the controller failed (a plugin's or Python exception, a wrong
//       return type, a non-finite command) or the robot's state went non-finite; the message says which and
//       at which tick, and the outputs up to that tick are written with that status
//   5   the run stopped early: a plugin's or Python controller's step did not return within
//       control.step_timeout_s; the outputs up to that tick are written with status
//       controller_timeout, and the program exits without waiting for the step's thread
//   129 stopped by SIGHUP (the terminal closed), 130 by SIGINT (Ctrl-C), 143 by SIGTERM (kill):
//       128 + the signal's number, as a shell reports a signal. The run stops at the next tick
//       the same way for all three: a HIL board is sent DISARM, the temporaries are removed and
//       no output file is left under its real name
#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <thread>

#include "apps/bench_command.h"
#include "apps/cli_checks.h"
#include "apps/compare_command.h"
#include "apps/experiment_command.h"
#include "apps/identify_command.h"
#include "apps/plot_command.h"
#include "controllers/lqr_report.h"
#include "core/error.h"
#include "plugins/guard.h"
#include "plugins/loader.h"
#include "sim/install_paths.h"
#include "sim/metrics.h"
#include "sim/output_path.h"
#include "sim/run.h"
#include "sim/scenario.h"
#ifdef TRACKBENCH_WITH_PYTHON
#include "python/bindings.h"  // Python controllers: `plugins: [x.py]`
#endif

namespace fs = std::filesystem;
using namespace trackbench;

namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_stop_signal{0};  // lock-free, so a handler may store it
extern "C" void on_stop_signal(int signal_number) {
  g_stop_signal.store(signal_number);
  g_stop.store(true);
}

// SIGINT, SIGTERM and SIGHUP all stop a run (or an experiment) at the next tick the same way.
void stop_on_signals() {
  for (const int signal_number : {SIGINT, SIGTERM, SIGHUP}) std::signal(signal_number, on_stop_signal);
}

const char* signal_name(int signal_number) {
  switch (signal_number) {
    case SIGHUP: return "SIGHUP";
    case SIGTERM: return "SIGTERM";
    default: return "SIGINT";
  }
}

std::vector<Override> parse_overrides(const std::vector<std::string>& sets) {
  std::vector<Override> out;
  for (const auto& s : sets) out.push_back(parse_override(s));
  return out;
}

// --frames and --video are shorthands for the render block's keys.
std::vector<Override> overrides_with_flags(const std::vector<std::string>& sets, bool frames, bool video) {
  std::vector<Override> out = parse_overrides(sets);
  if (frames || video) out.push_back({"render.enabled", "true"});
  if (video) out.push_back({"render.video", "true"});
  return out;
}

int run_command(const std::string& scenario_path, const std::string& entry, std::string out_dir,
                const std::vector<Override>& overrides, bool quiet) {
  const Scenario scenario = load_scenario(scenario_path, overrides, entry);
  for (const auto& n : scenario.notes) std::cerr << "trackbench: " << n << "\n";
  for (const auto& w : scenario.warnings) std::cerr << "trackbench: warning: " << w << "\n";
  if (out_dir.empty()) out_dir = (fs::path("runs") / scenario.name).string();
  if (const std::string bad = output_folder_problem(out_dir); !bad.empty())
    throw ConfigError("output folder " + out_dir + ": " + bad);
  stop_on_signals();
  RunOptions options;
  options.out_dir = out_dir;
  options.progress = !quiet;
  options.quiet = quiet;
  options.stop = &g_stop;
  const RunResult result = run_scenario(scenario, options);
  if (result.status == "interrupted") {
    const int signal_number = g_stop_signal.load();
    std::cerr << "trackbench: interrupted (" << signal_name(signal_number) << ") at t = "
              << static_cast<double>(result.ticks) * scenario.period_s << " s; no outputs written\n";
    return 128 + signal_number;
  }
  if (result.status == "fault") {
    std::cerr << "trackbench: " << result.message << "\n";
    return 3;
  }
  if (result.status == "controller_error" || result.status == "non_finite") {
    std::cerr << "trackbench: " << result.message << "; outputs up to that tick in " << out_dir << "\n";
    return 4;
  }
  if (result.status == "controller_timeout") {
    std::cerr << "trackbench: " << result.message << "; outputs up to that tick in " << out_dir
              << "; the step is left running and the program exits without waiting for it\n";
    return 5;
  }
  if (!quiet) {
    double max_err = 0, run_max_err = 0, window_start = 0, rtf = 0;
    for (const auto& [k, v] : result.metrics) {
      if (k == "max_error_norm_m") max_err = v;
      if (k == "run_max_error_norm_m") run_max_err = v;
      if (k == "window_start_s") window_start = v;
      if (k == "real_time_factor") rtf = v;
    }
    std::printf("%s: %lld ticks, max error %.4f m from t = %g s on (%.4f m over the whole run), %.0fx real time\n"
                "results in %s\n",
                scenario.name.c_str(), static_cast<long long>(result.ticks), max_err, window_start, run_max_err, rtf,
                out_dir.c_str());
  }
  return 0;
}

}  // namespace

int trackbench_main(int argc, char** argv);

// A plugin's or Python step left running (past control.step_timeout_s, or interrupted) may still
// use the controller, the registries or the interpreter: the program then ends with _exit, once
// its outputs are written and its streams flushed, so that no destructor runs under it or waits
// for it (plugins/guard.h).
int main(int argc, char** argv) {
  const int rc = trackbench_main(argc, argv);
  if (abandoned_controller_threads() > 0) {
    std::cout.flush();
    std::cerr.flush();
    std::fflush(nullptr);
    std::_Exit(rc);
  }
  return rc;
}

int trackbench_main(int argc, char** argv) {
#ifdef TRACKBENCH_WITH_PYTHON
  trackbench::python::install_plugin_loader();
#endif
  CLI::App app{"trackbench: a testbed for trajectory-tracking controllers of differential-drive robots"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "trackbench 0.1.0");

  std::string scenario_path, out_dir;
  std::vector<std::string> sets;
  bool quiet = false, frames = false, video = false, no_plots = false, no_report = false;
  CLI::App* run = app.add_subcommand("run", "run one scenario and write trajectory.csv, metrics.json, "
                                            "scenario.resolved.yaml");
  run->add_option("scenario", scenario_path, "scenario file (YAML)")->required();
  std::string entry;
  run->add_option("--out", out_dir, "output folder (default runs/<scenario name>)");
  run->add_option("--entry", entry, "in a file with a compare: list, the one run of the list to run");
  run->add_option("--set", sets, "override a scenario key: --set controller.k_rho=0.3 (repeatable)");
  run->add_flag("--quiet,-q", quiet, "no progress line and no summary");
  run->add_flag("--frames", frames, "write PNG frames and trajectory.png (render.enabled=true)");
  run->add_flag("--video", video, "also write run.mp4 from the frames, if ffmpeg is installed");

  std::vector<std::string> compare_paths;
  std::string compare_out = "runs/compare";
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  CLI::App* compare = app.add_subcommand("compare", "run several controllers on the same setup and write "
                                                    "comparison.csv, comparison.md, comparison.json");
  compare->add_option("scenarios", compare_paths, "scenario files (each its compare: list, or its one run)")
      ->required();
  compare->add_option("--out", compare_out, "output folder (default runs/compare)");
  compare->add_option("--set", sets, "override a key of every run (--set controller.k_rho=0.3), or of the run "
                                     "named NAME only (--set NAME.controller.k_rho=0.3) (repeatable)");
  compare->add_option("--jobs,-j", jobs, "runs in parallel (default: the number of cores)")->check(CLI::Range(1, 256));
  compare->add_flag("--quiet,-q", quiet, "no progress and no table on stdout");
  compare->add_flag("--frames", frames, "write PNG frames and trajectory.png of every run");
  compare->add_flag("--video", video, "also write run.mp4 of every run, if ffmpeg is installed");
  compare->add_flag("--no-plots", no_plots, "do not run scripts/plot.py on the comparison");
  compare->add_flag("--no-report", no_report, "do not write report.html (scripts/report.py) after the plots");
  std::string sweep_text;
  compare->add_option("--sweep", sweep_text,
                      "repeat the runs the key reaches for each value: --sweep reference.period_s=50,100,200,400, "
                      "or one run's key: --sweep polar.controller.k_rho=0.1,0.4 (runs named <run>@<value>; "
                      "sweep.csv lists the metrics against the value)");

  std::string experiment_path, experiment_out, shard;
  bool no_stats = false;
  CLI::App* experiment = app.add_subcommand(
      "experiment", "run the experiment: block of a scenario file (grid and Monte Carlo trials of every compare "
                    "entry) and write trials.csv, the summary, the paired comparison and plots");
  experiment->add_option("scenario", experiment_path, "scenario file with an experiment: block")->required();
  experiment->add_option("--out", experiment_out, "output folder (default runs/<file name>_experiment); a rerun into "
                                                  "it resumes");
  experiment->add_option("--set", sets, "override a key of every run before the experiment's values (repeatable)");
  experiment->add_option("--jobs,-j", jobs, "cells in parallel (default: the number of cores)")->check(CLI::Range(1, 256));
  experiment->add_option("--shard", shard, "run only shard I of N (cells with index % N == I): --shard 0/4; "
                                           "combine with `trackbench merge`");
  experiment->add_flag("--quiet,-q", quiet, "no progress line and no verdict on stdout");
  experiment->add_flag("--no-stats", no_stats, "only trials.csv: no summary, statistics, plots or report");
  experiment->add_flag("--no-report", no_report, "do not write report.html after the statistics");

  std::vector<std::string> merge_dirs;
  std::string merge_out;
  CLI::App* merge = app.add_subcommand("merge", "combine the shard folders of one experiment into one, byte for byte "
                                                "the one-machine run, and write its statistics");
  merge->add_option("dirs", merge_dirs, "shard folders (each from `trackbench experiment --shard I/N`)")->required();
  merge->add_option("--out", merge_out, "output folder")->required();
  merge->add_flag("--quiet,-q", quiet, "no verdict on stdout");
  merge->add_flag("--no-stats", no_stats, "only trials.csv");
  merge->add_flag("--no-report", no_report, "do not write report.html after the statistics");

  std::vector<std::string> plot_dirs;
  std::string plot_out;
  CLI::App* plot = app.add_subcommand("plot", "plot runs or a comparison (PNG and SVG, with matplotlib)");
  plot->add_option("dirs", plot_dirs, "run folders, or one comparison folder")->required();
  plot->add_option("--out", plot_out, "output folder (default DIR/plots)");

  std::string report_dir;
  CLI::App* report_cmd = app.add_subcommand("report", "write report.html of a comparison or experiment folder: one "
                                                  "self-contained page (compare and experiment do it themselves)");
  report_cmd->add_option("dir", report_dir, "a comparison or experiment folder")->required();

  LqrReportRequest lqr_request;
  std::string lqr_model = "models/motor_paper.yaml";
  bool lqr_tracking = false;
  CLI::App* lqr = app.add_subcommand("lqr", "print the LQR gain and closed-loop poles for a motor model and weights "
                                            "(the paper's K), or for the tracking form at a reference speed");
  lqr->add_option("--model", lqr_model, "motor model file (default models/motor_paper.yaml)");
  lqr->add_flag("--servo", "per-wheel speed servo with integral action (the paper's LQR; the default)");
  lqr->add_flag("--tracking", lqr_tracking, "the unicycle tracking-error form instead");
  // CLI11's PositiveNumber and Range let NaN through (it fails every comparison): these do not.
  lqr->add_option("--q", lqr_request.q, "state weight: Q = q I (default 0.98)")->check(cli::finite_positive(1e12));
  lqr->add_option("--r", lqr_request.r, "input weight: R = r (servo) or r I2 (tracking) (default 30.2)")
      ->check(cli::finite_positive(1e12));
  // Bounded: beyond these the linearised model is meaningless and the Riccati solve returns K = 0.
  lqr->add_option("--v-r", lqr_request.v_r_mps, "tracking form: reference speed [m/s], |v_r| <= 100")
      ->check(cli::finite_in(-100.0, 100.0));
  lqr->add_option("--omega-r", lqr_request.omega_r_radps, "tracking form: reference yaw rate [rad/s], |omega_r| <= 100")
      ->check(cli::finite_in(-100.0, 100.0));
  CLI::Option* lqr_period =
      lqr->add_option("--period", lqr_request.period_s,
                      "control period [s]: the tracking form's, and the servo's motor model is converted to it "
                      "(default: a discrete model file's own Ts_s, 10 ms for the other forms)")
          ->check(cli::finite_positive(60.0));

  IdentifyRequest identify_request;
  CLI::App* identify = app.add_subcommand(
      "identify", "fit a motor model per wheel (and one for both) to a log: least squares, then output error; "
                  "writes motor model files that scenarios load (docs/identification.md)");
  identify->add_option("log", identify_request.log, "trajectory.csv of a run, or any CSV with a header of column names")
      ->required();
  identify->add_option("--columns", identify_request.columns,
                       "INPUT:OUTPUT column names of one channel (repeatable; default ul:wl and ur:wr, the motor "
                       "inputs and measured wheel speeds of trajectory.csv)")
      ->allow_extra_args(false);
  identify->add_option("--order", identify_request.order,
                       "model order, 1 to 3, kept as given (default: chosen with the delay on the validation data)");
  identify->add_option("--structure", identify_request.structure,
                       "free: any transfer function of the order (2n parameters); second_order: the paper's "
                       "structure, wn^2 K / (s^2 + 2 zeta wn s + wn^2) held at the sample time (3 parameters, "
                       "order 2; default free)");
  identify->add_option("--delay", identify_request.delay,
                       "input delay in ticks, or auto: chosen from 0 to 5 with the order on the validation data "
                       "(default auto)");
  identify->add_option("--split", identify_request.estimation_fraction,
                       "share of each record that estimates; the rest validates (default 0.5)");
  identify->add_option("--period", identify_request.period_s,
                       "sample time [s] (default: from the time column, which must be evenly spaced)");
  identify->add_option("--time-column", identify_request.time_column, "name of the time column (default t)");
  identify->add_option("--out", identify_request.out_dir, "output folder (default LOG's folder/identification)");
  identify->add_option("--reference-model", identify_request.reference_model,
                       "also score this motor model file on the log (fit %, rms error), e.g. "
                       "models/motor_paper.yaml against a run on the floor");
  identify->add_flag("--no-plot", "do not draw identification.png");
  identify->add_flag("--quiet,-q", identify_request.quiet, "print nothing on success");

  CLI::App* keys = app.add_subcommand("keys", "print the reference of every scenario key (Markdown)");
  std::vector<std::string> key_plugins;
  keys->add_option("--plugin", key_plugins, "also document the controllers and inner loops of a plugin file "
                                            "(.so or .py; repeatable)");

  CLI::App* metrics_cmd = app.add_subcommand(
      "metrics", "print the table of every metric a run writes: unit, window, how it is compared, its smallest "
                 "difference that matters and its definition (Markdown, as in docs/outputs.md)");

  std::string bench_scenario = "scenarios/default.yaml";
  int repeats = 3;
  CLI::App* bench = app.add_subcommand("bench", "measure steps/s and real-time factor of the testbed against a "
                                                "bare Bullet loop of the same model");
  bench->add_option("scenario", bench_scenario, "scenario file (default scenarios/default.yaml, the 60 s circle)");
  bench->add_option("--repeats", repeats, "repetitions of each loop; the best is reported")->check(CLI::Range(1, 100));
  bench->add_option("--set", sets, "override a scenario key (repeatable)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli::report_parse_error(app, e, "trackbench");
  }
  try {
    // A scenario named as the README names it (scenarios/default.yaml) is also found in the data
    // folder, as --model files are: an installed copy runs the shipped ones from any folder.
    for (auto* path : {&scenario_path, &experiment_path, &bench_scenario}) *path = resolve_data_path(*path);
    for (auto& path : compare_paths) path = resolve_data_path(path);
    if (*run) return run_command(scenario_path, entry, out_dir, overrides_with_flags(sets, frames, video), quiet);
    if (*plot) return run_plot(plot_dirs, plot_out);
    if (*report_cmd) return run_report(report_dir);
    if (*experiment) {
      stop_on_signals();
      return run_experiment_command(experiment_path, parse_overrides(sets), experiment_out, jobs, shard, quiet,
                                    !no_stats, &g_stop, &g_stop_signal, !no_report);
    }
    if (*merge) return run_merge_command(merge_dirs, merge_out, quiet, !no_stats, !no_report);
    if (*compare) {
      const Sweep sweep = sweep_text.empty() ? Sweep{} : parse_sweep(sweep_text);
      // The scripts of the plots and the report are asked for first (plot_command.h).
      if (!no_plots) plot_script();
      if (!no_report) report_script();
      const int rc =
          run_compare(compare_paths, overrides_with_flags(sets, frames, video), compare_out, jobs, quiet, sweep);
      if (rc != 0) return rc;
      // The plots and the report are part of a comparison, but a machine without matplotlib or
      // jinja2 still gets its tables. The report comes after the plots: it embeds them.
      if (!no_plots && run_plot({compare_out}, "") != 0)
        std::cerr << "trackbench compare: the comparison is complete; plotting failed (see above)\n";
      if (!no_report && run_report(compare_out) != 0)
        std::cerr << "trackbench compare: the comparison is complete; report.html failed (see above)\n";
      return 0;
    }
    if (*lqr) {
      lqr_request.servo = !lqr_tracking;
      lqr_request.motor = load_motor_model(resolve_data_path(lqr_model), lqr_period->count() ? lqr_request.period_s : 0.0);
      try {
        const LqrReport report = make_lqr_report(lqr_request);
        std::cout << format_lqr_report(lqr_request, report);
      } catch (const std::invalid_argument& e) {
        throw ConfigError(lqr_model + ": " + e.what());
      }
      return 0;
    }
    if (*identify) {
      identify_request.plot = identify->count("--no-plot") == 0;
      identify_request.order_given = identify->count("--order") > 0;
      return run_identify(identify_request);
    }
    if (*bench) return run_bench(load_scenario(bench_scenario, parse_overrides(sets)), repeats);
    if (*metrics_cmd) {
      std::cout << metric_table_markdown();
      return 0;
    }
    if (*keys) {
      for (const auto& file : key_plugins) {
        std::error_code ec;
        if (!fs::is_regular_file(file, ec)) throw ConfigError("--plugin " + file + ": no such file");
        try {
          load_plugin(fs::weakly_canonical(fs::absolute(file)).string());
        } catch (const InstallError&) {
          throw;
        } catch (const std::exception& e) {
          throw ConfigError("--plugin " + file + ": " + e.what());
        }
      }
      std::cout << scenario_keys_markdown();
      return 0;
    }
  } catch (const ConfigError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const InstallError& e) {
    std::cerr << "trackbench: installation: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "trackbench: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
