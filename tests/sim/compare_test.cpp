#include <gtest/gtest.h>

#include <algorithm>

#include "cli_helpers.h"

namespace trackbench {
namespace {

using testing::fresh_dir;
using testing::read_text;
using testing::run_cli;

const std::string kTable1 = std::string(TRACKBENCH_SOURCE_DIR) + "/scenarios/paper/table1.yaml";

TEST(Compare, WritesEachRunAndTheComparisonFilesWithThePaperBesideOurs) {
  const auto dir = fresh_dir("compare_files");
  const auto r = run_cli("compare " + kTable1 + " --out " + dir.string() + " --quiet --set duration_s=5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* run : {"polar", "lqr"})
    for (const char* f : {"trajectory.csv", "metrics.json", "scenario.resolved.yaml"})
      EXPECT_TRUE(std::filesystem::exists(dir / run / f)) << run << "/" << f;
  const std::string csv = read_text(dir / "comparison.csv");
  EXPECT_EQ(csv.rfind("name,max_error_norm_m,rms_error_m,max_abs_ex_m,max_abs_ey_m,max_abs_ex_pct,max_abs_ey_pct,axis_max_norm_m,", 0), 0u) << csv;
  EXPECT_NE(csv.find("\npolar,"), std::string::npos);
  EXPECT_NE(csv.find("\nlqr,"), std::string::npos);
  const std::string md = read_text(dir / "comparison.md");
  EXPECT_NE(md.find("| metric | polar | polar (paper) | lqr | lqr (paper) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| axis_max_norm_m |"), std::string::npos);
  EXPECT_NE(md.find("| 0.198 |"), std::string::npos);
  EXPECT_NE(read_text(dir / "comparison.json").find("\"paper_reference\": {\"lqr\": {\"axis_max_norm_m\": 0.144"), std::string::npos);
}

TEST(Compare, ParallelRunsGiveTheSameLogsAsOneAtATime) {
  const auto one = fresh_dir("compare_serial"), two = fresh_dir("compare_parallel");
  ASSERT_EQ(run_cli("compare " + kTable1 + " --out " + one.string() + " --quiet --jobs 1 --set duration_s=10").exit_code, 0);
  ASSERT_EQ(run_cli("compare " + kTable1 + " --out " + two.string() + " --quiet --jobs 2 --set duration_s=10").exit_code, 0);
  for (const char* run : {"polar", "lqr"}) {
    const std::string a = read_text(one / run / "trajectory.csv");
    EXPECT_GT(a.size(), 1000u);
    EXPECT_EQ(a, read_text(two / run / "trajectory.csv")) << run;
  }
}

TEST(Compare, RefusesAPaperReferenceToAnUnknownRun) {
  const auto dir = fresh_dir("compare_bad_ref");
  const std::string path = testing::write_text(dir / "bad.yaml",
                                               "duration_s: 1\ncompare:\n  - {name: a, controller: {name: polar}}\n"
                                               "paper_reference:\n  b: {axis_max_norm_m: 0.1}\n");
  const auto r = run_cli("compare " + path + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, path + ":5: paper_reference.b: no run of this name in compare\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(Compare, RefusesAnImpossibleGainNamingTheKey) {
  const auto dir = fresh_dir("compare_bad_gain");
  const std::string path = testing::write_text(dir / "bad.yaml",
                                               "duration_s: 1\ncompare:\n  - name: a\n    controller: {name: polar, k_alpha: 0.1}\n");
  const auto r = run_cli("compare " + path + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output.rfind(path + ":4: controller.k_alpha: ", 0), 0u) << r.output;
}

TEST(Compare, SweepRepeatsEveryRunForEachValueAndTabulatesThem) {
  const auto dir = fresh_dir("compare_sweep");
  const auto r = run_cli("compare " + kTable1 + " --out " + dir.string() +
                         " --quiet --no-plots --set duration_s=20 --sweep reference.period_s=50,200");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* run : {"polar@50", "polar@200", "lqr@50", "lqr@200"})
    EXPECT_TRUE(std::filesystem::exists(dir / run / "trajectory.csv")) << run;
  const std::string csv = read_text(dir / "sweep.csv");
  EXPECT_EQ(csv.rfind("name,reference.period_s,max_error_norm_m,", 0), 0u) << csv;
  EXPECT_NE(csv.find("\npolar,50,"), std::string::npos);
  EXPECT_NE(csv.find("\nlqr,200,"), std::string::npos);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
  // The polar law lags by about v_r / k_rho: four times the speed, several times the error.
  auto metric = [&](const std::string& prefix) {
    const auto at = csv.find("\n" + prefix);
    const auto start = csv.find(',', csv.find(',', at + 1) + 1) + 1;
    return std::stod(csv.substr(start, csv.find(',', start) - start));
  };
  EXPECT_GT(metric("polar,50,"), 2.0 * metric("polar,200,"));
}

TEST(Compare, RefusesAMalformedSweep) {
  const auto r = run_cli("compare " + kTable1 + " --sweep reference.period_s");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "--sweep reference.period_s: expected key.path=value1,value2,...\n");
}

TEST(LqrCommand, PrintsTheServoGainBesideThePapersK) {
  const auto r = run_cli("lqr --model models/motor_paper.yaml --servo --q 0.98 --r 30.2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("K_x (on the motor state) = [-0.782091 0.00998683]"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("paper: [-0.7824 0.01]"), std::string::npos);
}

TEST(LqrCommand, RefusesAMissingModelFile) {
  const auto r = run_cli("lqr --model /nonexistent/motor.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "/nonexistent/motor.yaml: no such file\n");
}

}  // namespace
}  // namespace trackbench
