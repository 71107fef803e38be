// C++ controller plugins, through the command line as a user meets them: a scenario lists the
// shared library under `plugins:` and names its controllers like built-ins.
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <utility>
#include <vector>

#include "sim/run.h"

#include "cli_helpers.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

using testing::CliResult;
using testing::fresh_dir;
using testing::read_text;
using testing::run_cli;
using testing::write_text;

using trackbench::testing::kScenarios;

// The paper's circle (scenarios/paper/circle_polar.yaml) with `controller_line` and `extra`.
std::string circle_with(const std::string& plugin, const std::string& controller_line, const std::string& extra = "") {
  return "duration_s: 200\nplugins: [" + plugin + "]\ninitial_pose: {x: 1.0, y: 0.0, theta: 0.0}\n"
         "reference: {type: circle, radius_m: 1.0, center: [0, 0], period_s: 200, direction: ccw}\n" +
         controller_line + "\ninner_loop: {name: lqr_servo, q: 0.98, r: 30.2}\n" + extra;
}

TEST(Plugin, ThePluginPolarLawGivesTheBuiltInsTrajectoryByteForByteOnTableI) {
  const auto dir = fresh_dir("plugin_polar_identical");
  const std::string path = write_text(dir / "plugin.yaml",
                                      circle_with(trackbench::testing::built(EXAMPLE_PLUGIN), "controller: {name: plugin_polar, k_rho: 0.2, "
                                                                  "k_alpha: 0.39, k_beta: -0.1}"));
  auto r = run_cli("run " + path + " --quiet --out " + (dir / "plugin").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_cli("run " + kScenarios + "paper/circle_polar.yaml --quiet --out " + (dir / "builtin").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string plugin_csv = read_text(dir / "plugin" / "trajectory.csv");
  EXPECT_EQ(std::count(plugin_csv.begin(), plugin_csv.end(), '\n'), 20001);  // header + 200 s at 10 ms
  EXPECT_EQ(plugin_csv, read_text(dir / "builtin" / "trajectory.csv"));
  // The resolved scenario names the plugin by its absolute path, so it repeats the run.
  const std::string resolved = read_text(dir / "plugin" / "scenario.resolved.yaml");
  EXPECT_NE(resolved.find("plugins:\n  - \"" + trackbench::testing::built(EXAMPLE_PLUGIN) + "\""), std::string::npos) << resolved;
  r = run_cli("run " + (dir / "plugin" / "scenario.resolved.yaml").string() + " --quiet --set duration_s=10 --out " +
              (dir / "again").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(plugin_csv.rfind(read_text(dir / "again" / "trajectory.csv"), 0), 0u);
}

TEST(Plugin, ComparesAPluginControllerAndAPluginWheelLoopBesideBuiltIns) {
  const auto dir = fresh_dir("plugin_compare");
  const std::string path = write_text(
      dir / "mixed.yaml",
      circle_with(trackbench::testing::built(EXAMPLE_PLUGIN), "controller: {name: polar}",
                  "compare:\n  - {name: builtin, controller: {name: polar}}\n"
                  "  - {name: plugin, controller: {name: plugin_polar}}\n"
                  "  - {name: plugin_loop, controller: {name: polar}, inner_loop: {name: plugin_p, k_p: 2}}\n"));
  const auto r = run_cli("compare " + path + " --quiet --no-plots --set duration_s=20 --sweep plugin.controller.k_rho=0.1,0.3 --out " +
                         (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string csv = read_text(dir / "out" / "comparison.csv");
  for (const char* run : {"\nbuiltin,", "\nplugin@0.1,", "\nplugin@0.3,", "\nplugin_loop,"})
    EXPECT_NE(csv.find(run), std::string::npos) << run << " in\n" << csv;
  EXPECT_NE(read_text(dir / "out" / "plugin@0.3" / "scenario.resolved.yaml").find("  k_rho: 0.3\n"), std::string::npos);
  EXPECT_NE(read_text(dir / "out" / "plugin_loop" / "scenario.resolved.yaml").find("inner_loop:\n  name: \"plugin_p\"\n  k_p: 2\n"),
            std::string::npos);
  // The wheel loop is another controller of the motors: another trajectory.
  EXPECT_NE(read_text(dir / "out" / "plugin_loop" / "trajectory.csv"), read_text(dir / "out" / "builtin" / "trajectory.csv"));
}

TEST(Plugin, APluginControllersKeysAreValidatedLikeABuiltInsAndNamedByLine) {
  const auto dir = fresh_dir("plugin_bad_key");
  const std::string path = write_text(dir / "bad.yaml", circle_with(trackbench::testing::built(EXAMPLE_PLUGIN), "controller: {name: plugin_polar, k_rho: -1}"));
  auto r = run_cli("run " + path + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, path + ":5: controller.k_rho: must be > 0 for stability (-1)\n");
  r = run_cli("run " + path + " --out " + (dir / "out").string() + " --set controller.k_x=1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "--set controller.k_x=1: controller.k_x: unknown key (known: name, k_rho, k_alpha, k_beta)\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

struct BadPlugin {
  const char* what;
  std::string file;
  std::string message;  // after "FILE:2: plugins[0]: "
};

class PluginRefused : public ::testing::TestWithParam<BadPlugin> {};

TEST_P(PluginRefused, WithOneLineNamingTheFileLineAndKeyAndNothingWritten) {
  const auto dir = fresh_dir(std::string("plugin_refused_") + GetParam().what);
  const std::string path = write_text(dir / "s.yaml", circle_with(GetParam().file, "controller: {name: polar}"));
  const auto r = run_cli("run " + path + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, path + ":2: plugins[0]: " + GetParam().message + "\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

INSTANTIATE_TEST_SUITE_P(
    Plugins, PluginRefused,
    ::testing::Values(
        BadPlugin{"missing", "/nonexistent/p.so", "no such file '/nonexistent/p.so' (looked for /nonexistent/p.so)"},
        BadPlugin{"no_entry", trackbench::testing::built(NO_ENTRY_PLUGIN),
                  "not a trackbench plugin: no trackbench_plugin_abi entry point (define one with TRACKBENCH_PLUGIN, "
                  "plugins/plugin.h)"},
        BadPlugin{"old_abi", trackbench::testing::built(OLD_ABI_PLUGIN),
                  "built against trackbench 0.0.1, plugin interface 1, libstdc++ cxx11 ABI 1; this is trackbench 0.1.0, "
                  "plugin interface 1, libstdc++ cxx11 ABI 1: rebuild the plugin"},
        BadPlugin{"clash", trackbench::testing::built(CLASH_PLUGIN), "controller 'polar' clashes with the built-in of that name"}),
    [](const ::testing::TestParamInfo<BadPlugin>& p) { return std::string(p.param.what); });

TEST(Plugin, AScenarioThatDoesNotListThePluginCannotNameItsController) {
  // Both files in one comparison, so the plugin is loaded in the process when the second is read.
  const auto dir = fresh_dir("plugin_not_listed");
  const std::string with = write_text(dir / "with.yaml", circle_with(trackbench::testing::built(EXAMPLE_PLUGIN), "controller: {name: plugin_polar}"));
  const std::string without = write_text(dir / "without.yaml", "duration_s: 1\ncontroller: {name: plugin_polar}\n");
  const auto r = run_cli("compare " + with + " " + without + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, without + ":2: controller.name: 'plugin_polar' comes from the plugin " + trackbench::testing::built(EXAMPLE_PLUGIN) +
                          ", which this scenario does not list under plugins:\n");
}

TEST(Plugin, ANonFiniteCommandStopsTheRunAtThatTickWithExitCode4AndTheOutputsBeforeIt) {
  const auto dir = fresh_dir("plugin_nan");
  const std::string path = write_text(dir / "nan.yaml", "duration_s: 5\nplugins: [" + trackbench::testing::built(NAN_PLUGIN) +
                                                            "]\ncontroller: {name: nan_after_1s}\n");
  const auto r = run_cli("run " + path + " --quiet --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_EQ(r.output, "trackbench: controller 'nan_after_1s' returned a non-finite command (v = nan) at tick 100 "
                      "(t = 1 s); outputs up to that tick in " + (dir / "out").string() + "\n");
  // Ticks 0..99 (t < 1 s) are logged, and nothing after; no NaN anywhere.
  const std::string csv = read_text(dir / "out" / "trajectory.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 101);
  EXPECT_EQ(csv.find("nan"), std::string::npos);
  const std::string metrics = read_text(dir / "out" / "metrics.json");
  EXPECT_NE(metrics.find("\"status\": \"controller_error\""), std::string::npos) << metrics;
  EXPECT_NE(metrics.find("\"control_ticks\": 100"), std::string::npos) << metrics;
  // The metrics of the ticks run are numbers (only a metric that does not apply, such as a
  // recovery time without a push, may be null).
  for (const char* key : {"run_max_error_norm_m", "run_rms_error_m", "final_x_m", "final_theta_rad"})
    EXPECT_EQ(metrics.find("\"" + std::string(key) + "\": null"), std::string::npos) << key << "\n" << metrics;
  // The tracking window starts at a quarter of the 5 s asked for, 1.25 s: no tick run reached it,
  // so its figures are null, not zeros.
  for (const char* key : {"max_error_norm_m", "rms_error_m", "max_heading_error_rad"})
    EXPECT_NE(metrics.find("\"" + std::string(key) + "\": null"), std::string::npos) << key << "\n" << metrics;
}

// ---- faulty plugins: a controller that fails ends the run, not the program (plugins/guard.h) ------

// The exit status of a command as a shell reports it (128 + the signal's number when a signal
// ended it), and what it printed without that line.
CliResult run_reporting_status(const std::string& command) {
  CliResult r = testing::run_shell("(" + command + ") 2>&1; echo \"exit status $?\"");
  const std::size_t at = r.output.rfind("exit status ");
  if (at == std::string::npos) return r;
  r.exit_code = std::stoi(r.output.substr(at + 12));
  r.output.erase(at);
  return r;
}

// The files a run left in its folder, temporaries included; "" for none.
std::string files_in(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : " ") + n;
  return out;
}

// A 3 s run of one of tests/plugins/fixtures/faulty_plugin.cpp's controllers, which fail at tick
// 100 (t = 1 s).
struct FaultyRun {
  std::filesystem::path dir, out;
  std::string scenario;
  CliResult result;
};
FaultyRun run_faulty(const std::string& controller, const std::string& args = "") {
  FaultyRun run;
  run.dir = fresh_dir("plugin_faulty_" + controller);
  run.out = run.dir / "out";
  run.scenario = write_text(run.dir / "s.yaml", "duration_s: 3\nplugins: [" + trackbench::testing::built(FAULTY_PLUGIN) +
                                                    "]\ncontroller: {name: " + controller + "}\n");
  run.result = run_reporting_status(trackbench::testing::built(TRACKBENCH_EXE) + " run " + run.scenario +
                                    " --quiet --out " + run.out.string() + " " + args);
  return run;
}

std::string faulty_label(const std::string& controller) {
  return "controller '" + controller + "' (plugin " + trackbench::testing::built(FAULTY_PLUGIN) + ")";
}

// Ticks 0..99 (t < 1 s) logged, the failing tick and none after it; metrics.json says why.
void expect_outputs_up_to_tick_100(const FaultyRun& run, const std::string& status) {
  EXPECT_EQ(files_in(run.out), "metrics.json scenario.resolved.yaml trajectory.csv");
  const std::string csv = read_text(run.out / "trajectory.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 101);  // the header and 100 ticks
  EXPECT_EQ(csv.substr(csv.rfind('\n', csv.size() - 2) + 1, 5), "0.99,");  // the last row is tick 99
  const std::string metrics = read_text(run.out / "metrics.json");
  EXPECT_NE(metrics.find("\"status\": \"" + status + "\""), std::string::npos) << metrics;
  EXPECT_NE(metrics.find("\"control_ticks\": 100"), std::string::npos) << metrics;
}

struct CaughtFault {
  const char* controller;
  std::string what;  // after the label
};

class PluginFaultCaught : public ::testing::TestWithParam<CaughtFault> {};

TEST_P(PluginFaultCaught, EndsTheRunWithExit4ControllerErrorAndTheOutputsUpToThatTick) {
  const FaultyRun run = run_faulty(GetParam().controller);
  EXPECT_EQ(run.result.exit_code, 4) << run.result.output;
  EXPECT_EQ(run.result.output, "trackbench: " + faulty_label(GetParam().controller) + ": " + GetParam().what +
                                   " at tick 100 (t = 1 s); outputs up to that tick in " + run.out.string() + "\n");
  expect_outputs_up_to_tick_100(run, "controller_error");
}

INSTANTIATE_TEST_SUITE_P(
    Plugins, PluginFaultCaught,
    ::testing::Values(CaughtFault{"throw_error_step", "step() threw std::runtime_error: the gains went stale"},
                      CaughtFault{"throw_int_step", "step() threw int, which is not a std::exception"}),
    [](const ::testing::TestParamInfo<CaughtFault>& p) { return std::string(p.param.controller); });

TEST(PluginFault, AResetThatThrowsAnIntEndsTheRunAtTick0WithExit4AndAnEmptyLog) {
  const FaultyRun run = run_faulty("throw_int_reset");
  EXPECT_EQ(run.result.exit_code, 4) << run.result.output;
  EXPECT_EQ(run.result.output, "trackbench: " + faulty_label("throw_int_reset") +
                                   ": reset() threw int, which is not a std::exception at tick 0 (t = 0 s); outputs up "
                                   "to that tick in " + run.out.string() + "\n");
  EXPECT_EQ(files_in(run.out), "metrics.json scenario.resolved.yaml trajectory.csv");
  EXPECT_EQ(read_text(run.out / "trajectory.csv"), trajectory_csv_header());
}

TEST(PluginFault, ACreateThatReturnsNullIsRefusedAtLoadWithExit2AndNothingWritten) {
  const FaultyRun run = run_faulty("null_create");
  EXPECT_EQ(run.result.exit_code, 2) << run.result.output;
  EXPECT_EQ(run.result.output, run.scenario + ":3: controller: cannot be built: " + faulty_label("null_create") +
                                   ": create() returned no controller (a null pointer)\n");
  EXPECT_FALSE(std::filesystem::exists(run.out));
}

TEST(PluginFault, AStepThatNeverReturnsEndsTheRunAtItsDeadlineWithExit5AndTheOutputsUpToThatTick) {
  const FaultyRun run = run_faulty("loop_step", "--set control.step_timeout_s=0.5");
  EXPECT_EQ(run.result.exit_code, 5) << run.result.output;
  EXPECT_EQ(run.result.output, "loop_step: looping\ntrackbench: " + faulty_label("loop_step") +
                                   ": step() did not return within control.step_timeout_s = 0.5 s at tick 100 (t = 1 "
                                   "s); outputs up to that tick in " + run.out.string() +
                                   "; the step is left running and the program exits without waiting for it\n");
  expect_outputs_up_to_tick_100(run, "controller_timeout");
  EXPECT_NE(read_text(run.out / "scenario.resolved.yaml").find("  step_timeout_s: 0.5\n"), std::string::npos);
}

TEST(PluginFault, SigintStopsARunWhoseStepNeverReturns) {
  // The signal is sent once the step says it loops (at t = 1 s); the deadline (a minute) never
  // comes. "at t = 1 s": the run was stopped in that step.
  const auto dir = fresh_dir("plugin_faulty_sigint");
  const std::string path = write_text(dir / "s.yaml", "duration_s: 3\nplugins: [" + trackbench::testing::built(FAULTY_PLUGIN) +
                                                          "]\ncontroller: {name: loop_step}\n");
  const CliResult r = run_reporting_status("(" + trackbench::testing::built(TRACKBENCH_EXE) + " run " + path + " --quiet --out " +
                                           (dir / "out").string() +
                                           " --set control.step_timeout_s=60 2>" + (dir / "err").string() +
                                           " & pid=$!; until grep -q looping " + (dir / "err").string() +
                                           " || ! kill -0 $pid 2>/dev/null; do sleep 0.05; done; kill -INT $pid; wait $pid)");
  EXPECT_EQ(r.exit_code, 130) << r.output;
  EXPECT_EQ(read_text(dir / "err"), "loop_step: looping\ntrackbench: interrupted (SIGINT) at t = 1 s; no outputs written\n");
  EXPECT_EQ(files_in(dir / "out"), "");
}

class PluginCrash : public ::testing::TestWithParam<std::pair<const char*, int>> {};

TEST_P(PluginCrash, EndsTheProgramWithTheSignalAfterOneLineAndRemovesTheTemporaries) {
  const auto [controller, signal_number] = GetParam();
  const FaultyRun run = run_faulty(controller);
  EXPECT_EQ(run.result.exit_code, 128 + signal_number) << run.result.output;
  const std::string name = signal_number == SIGSEGV ? "SIGSEGV" : "SIGABRT";
  // The line, then what the shell says of a process a signal ended.
  EXPECT_EQ(run.result.output.rfind("trackbench: " + faulty_label(controller) + ": " + name +
                                        " in step() at tick 100 (t = 1 s); the temporaries are removed and the process "
                                        "ends with that signal\n",
                                    0),
            0u)
      << run.result.output;
  EXPECT_EQ(files_in(run.out), "");  // no .trajectory.csv.tmp
}

INSTANTIATE_TEST_SUITE_P(Plugins, PluginCrash,
                         ::testing::Values(std::make_pair("segv_step", SIGSEGV), std::make_pair("abort_step", SIGABRT)),
                         [](const ::testing::TestParamInfo<std::pair<const char*, int>>& p) {
                           return std::string(p.param.first);
                         });

// A copy of a real plugin, changed by `edit`, as plugins[0] of a scenario; the run's one line.
CliResult run_with_copy(const std::filesystem::path& dir, const std::function<void(std::string&)>& edit, std::string& path) {
  std::string bytes = read_text(trackbench::testing::built(EXAMPLE_PLUGIN));
  edit(bytes);
  std::ofstream(dir / "copy.so", std::ios::binary) << bytes;
  path = write_text(dir / "s.yaml", "duration_s: 1\nplugins: [" + (dir / "copy.so").string() + "]\ncontroller: {name: polar}\n");
  return run_cli("run " + path + " --quiet --out " + (dir / "out").string());
}

TEST(PluginFault, ATruncatedLibraryIsRefusedWithOneLineInsteadOfASigbus) {
  const auto dir = fresh_dir("plugin_truncated");
  std::size_t half = 0;
  std::string path;
  const CliResult r = run_with_copy(dir, [&](std::string& b) { b.resize(half = b.size() / 2); }, path);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  const std::string head = path + ":2: plugins[0]: truncated: its segment ";
  EXPECT_EQ(r.output.rfind(head, 0), 0u) << r.output;
  EXPECT_NE(r.output.find(", the file has " + std::to_string(half) + " (an incomplete copy?)\n"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1);
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(PluginFault, ALibraryForAnotherArchitectureIsRefusedNamingBoth) {
  // e_machine is the ELF header's 16-bit field at byte 18, in the file's byte order (little
  // endian on the machines this builds on).
#if defined(__aarch64__)
  const unsigned foreign = 62;  // EM_X86_64
  const std::string names = "built for x86-64, this machine is AArch64";
#else
  const unsigned foreign = 183;  // EM_AARCH64
  const std::string names = "built for AArch64, this machine is x86-64";
#endif
  const auto dir = fresh_dir("plugin_foreign");
  std::string path;
  const CliResult r = run_with_copy(dir, [&](std::string& b) {
    b[18] = static_cast<char>(foreign & 0xff);
    b[19] = static_cast<char>(foreign >> 8);
  }, path);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, path + ":2: plugins[0]: " + names + ": rebuild the plugin here\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(PluginFault, InAnExperimentAStuckCellFailsWithItsStatusAndTheExperimentGoesOn) {
  const auto dir = fresh_dir("plugin_faulty_experiment");
  const std::string path = write_text(
      dir / "e.yaml", "duration_s: 2\nplugins: [" + trackbench::testing::built(FAULTY_PLUGIN) +
                          "]\ncontrol: {step_timeout_s: 0.5}\ncompare:\n  - {name: good, controller: {name: open_loop}}\n"
                          "  - {name: stuck, controller: {name: loop_step}}\n  - {name: throws, controller: {name: "
                          "throw_int_step}}\nexperiment:\n  trials: 2\n");
  const CliResult r = run_reporting_status(trackbench::testing::built(TRACKBENCH_EXE) + " experiment " + path +
                                           " --quiet --no-stats -j 1 --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // Columns cell, grid_point, trial, seed, entry, status, ...: each entry's status in both trials.
  const std::string trials = read_text(dir / "out" / "trials.csv");
  const auto count = [&trials](const std::string& text) {
    std::size_t n = 0;
    for (std::size_t at = trials.find(text); at != std::string::npos; at = trials.find(text, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count(",good,completed,"), 2u) << trials;
  EXPECT_EQ(count(",stuck,controller_timeout,"), 2u) << trials;
  EXPECT_EQ(count(",throws,controller_error,"), 2u) << trials;
}

TEST(Plugin, KeysDocumentsAPluginsControllersAndInnerLoopsLikeBuiltIns) {
  const auto r = run_cli(std::string("keys --plugin ") + trackbench::testing::built(EXAMPLE_PLUGIN));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("## Controllers from plugins\n\n### controller.name: plugin_polar\n\nFrom `" +
                          trackbench::testing::built(EXAMPLE_PLUGIN) + "`."),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("| `controller.k_rho` | number | 1/s | `0.2` |"), std::string::npos);
  EXPECT_NE(r.output.find("### inner_loop.name: plugin_p"), std::string::npos);
  EXPECT_NE(r.output.find("| `inner_loop.k_p` | number |  | `0.5` | in [0, 10] |"), std::string::npos) << r.output;
  const auto bad = run_cli("keys --plugin /nonexistent.so");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.output, "--plugin /nonexistent.so: no such file\n");
}

TEST(Plugin, APluginGivenWithSetIsFoundFromTheWorkingFolder) {
  // In the scenario a path is relative to the scenario's folder; on the command line, to the
  // folder the command runs in.
  const auto dir = fresh_dir("plugin_from_set");
  std::filesystem::create_directories(dir / "work");
  std::filesystem::copy_file(trackbench::testing::built(EXAMPLE_PLUGIN), dir / "work" / "p.so");
  const std::string path = write_text(dir / "elsewhere.yaml", "duration_s: 1\ncontroller: {name: plugin_polar}\n");
  const std::string cmd = "cd " + (dir / "work").string() + " && " + trackbench::testing::built(TRACKBENCH_EXE) + " run " + path +
                          " --quiet --out out --set 'plugins=[p.so]' 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char buf[512];
  std::string output;
  while (fgets(buf, sizeof buf, pipe)) output += buf;
  EXPECT_EQ(pclose(pipe), 0) << output;
  EXPECT_NE(read_text(dir / "work" / "out" / "scenario.resolved.yaml").find((dir / "work" / "p.so").string()), std::string::npos);
}

}  // namespace
}  // namespace trackbench
