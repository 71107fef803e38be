// A control period that gives a run no tick, or more ticks than any run could take, is refused
// at load with one line naming control.period_s (it "completed" with no tick). Through the CLI.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "cli_helpers.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::read_text;
using testing::run_cli;
using testing::write_text;


TEST(ControlPeriod, APeriodThatGivesAbsurdlyManyTicksIsRefusedAtLoadWithOneLine) {
  // 60 s / 1e-30 s = 6e31 ticks: int64 cannot count them, and the run took none ("completed",
  // control_ticks 0, max_error_norm_m 0). 1e-19: 6e20 ticks, also past int64 (9.2e18).
  const auto dir = fresh_dir("control_period_tiny");
  const std::string scenario = trackbench::testing::source_dir() + "/scenarios/default.yaml";
  for (const char* p : {"1e-30", "1e-19", "1e-300"}) {
    const std::string set = std::string("--set control.period_s=") + p;
    const auto r = run_cli("run " + scenario + " -q " + set + " --out " + (dir / "run").string());
    EXPECT_EQ(r.exit_code, 2) << p << "\n" << r.output;
    EXPECT_EQ(r.output.rfind(set + ": control.period_s: duration_s / control.period_s = 60 s / " + p + " s is ", 0), 0u)
        << r.output;
    EXPECT_NE(r.output.find(" control ticks, more than the 1e+09 a run may take"), std::string::npos) << r.output;
    EXPECT_EQ(trackbench::testing::count_lines(r.output), 1u) << r.output;
    EXPECT_FALSE(fs::exists(dir / "run" / "metrics.json"));
  }
  // The same in a file, and through an experiment (nothing written).
  const std::string path =
      write_text(dir / "e.yaml", "duration_s: 1\ncontrol: {period_s: 1e-19}\nexperiment: {trials: 2}\n");
  const auto r = run_cli("experiment " + path + " -q --no-stats --out " + (dir / "exp").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(
      r.output.rfind(path + ":2: control.period_s: duration_s / control.period_s = 1 s / 1e-19 s is 1e+19 control "
                            "ticks, more than the 1e+09 a run may take",
                     0),
      0u)
      << r.output;
  EXPECT_EQ(trackbench::testing::count_lines(r.output), 1u) << r.output;
  EXPECT_FALSE(fs::exists(dir / "exp"));
}

TEST(ControlPeriod, ADurationShorterThanOnePeriodIsRefusedAsAPeriodThatGivesNoTick) {
  const auto dir = fresh_dir("control_period_long");
  const std::string path = write_text(dir / "short.yaml", "duration_s: 0.005\n");
  const auto r = run_cli("run " + path + " -q --out " + (dir / "run").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  // The file leaves control.period_s at its 10 ms default: the line is duration_s's.
  EXPECT_EQ(r.output,
            path + ":1: control.period_s: longer than duration_s (0.005 s): the run would take no control tick\n");
  EXPECT_FALSE(fs::exists(dir / "run" / "metrics.json"));
}

}  // namespace
}  // namespace trackbench
