// C++ controller plugins, through the command line as a user meets them: a scenario lists the
// shared library under `plugins:` and names its controllers like built-ins.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "cli_helpers.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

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
