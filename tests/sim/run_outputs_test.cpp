#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include "cli_helpers.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

using testing::fresh_dir;
using testing::read_text;
using testing::run_cli;

const std::string kStraight = trackbench::testing::source_dir() + "/scenarios/open_loop_straight.yaml";

TEST(RunOutputs, WritesTheThreeFilesWithTheDocumentedColumnsAndMetrics) {
  const auto dir = fresh_dir("outputs");
  const auto r = run_cli("run " + kStraight + " --out " + dir.string() + " --quiet --set duration_s=1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string csv = read_text(dir / "trajectory.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header.rfind("t,x,y,theta,x_ref,y_ref,theta_ref,", 0), 0u) << header;
  for (const char* col : {"v_cmd", "omega_cmd", "wl_cmd", "wr_cmd", "wl", "wr", "ul", "ur", "ex", "ey", "e_norm"})
    EXPECT_NE(("," + header + ",").find(std::string(",") + col + ","), std::string::npos) << col;
  // 1 s at 10 ms: 100 rows after the header.
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 101);

  const YAML::Node metrics = YAML::LoadFile((dir / "metrics.json").string());  // JSON is YAML
  for (const char* key : {"max_error_norm_m", "rms_error_m", "max_abs_ex_m", "max_abs_ey_m", "final_x_m", "final_y_m",
                          "final_theta_rad", "sim_time_s", "wall_time_s", "real_time_factor"})
    EXPECT_TRUE(metrics[key].IsDefined()) << key;
  EXPECT_DOUBLE_EQ(metrics["sim_time_s"].as<double>(), 1.0);
  EXPECT_EQ(metrics["status"].as<std::string>(), "completed");
  EXPECT_TRUE(std::filesystem::exists(dir / "scenario.resolved.yaml"));
  // No temporary file is left behind.
  for (const auto& e : std::filesystem::directory_iterator(dir)) EXPECT_NE(e.path().extension(), ".tmp");
}

TEST(RunOutputs, TwoRunsOfTheSameScenarioGiveByteIdenticalLogs) {
  const auto a = fresh_dir("determinism_a"), b = fresh_dir("determinism_b");
  const std::string common = " --quiet --set duration_s=3 --set controller.schedule=[[0,4,6]]";
  ASSERT_EQ(run_cli("run " + kStraight + " --out " + a.string() + common).exit_code, 0);
  ASSERT_EQ(run_cli("run " + kStraight + " --out " + b.string() + common).exit_code, 0);
  const std::string csv_a = read_text(a / "trajectory.csv");
  EXPECT_GT(csv_a.size(), 10000u);
  EXPECT_EQ(csv_a, read_text(b / "trajectory.csv"));
}

TEST(RunOutputs, TheResolvedScenarioRepeatsTheRunExactly) {
  const auto a = fresh_dir("resolved_a"), b = fresh_dir("resolved_b");
  ASSERT_EQ(run_cli("run " + kStraight + " --out " + a.string() + " --quiet --set duration_s=2").exit_code, 0);
  const auto r = run_cli("run " + (a / "scenario.resolved.yaml").string() + " --out " + b.string() + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_text(a / "trajectory.csv"), read_text(b / "trajectory.csv"));
}

TEST(RunOutputs, HelpListsTheRunOptions) {
  const auto r = run_cli("run --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* opt : {"--out", "--set", "--quiet"}) EXPECT_NE(r.output.find(opt), std::string::npos) << opt;
}

TEST(RunOutputs, UnknownSubcommandIsAUsageErrorWithExitCode2) {
  EXPECT_EQ(run_cli("fly").exit_code, 2);
}

}  // namespace
}  // namespace trackbench
