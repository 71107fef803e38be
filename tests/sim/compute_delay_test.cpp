// Computation in the loop (issue 22, item 3), through the command line:
// - control.compute_delay: fixed holds the earlier command for the delay: with a constant wheel
//   command from rest and the motor as the exact second-order response of
//   models/motor_paper_second_order.yaml, the wheel speed at tick k is the closed-form step
//   response at kT - d (zero before d), for a delay within the period and one past it; a delay of
//   two whole periods is the undelayed run two rows later, bit for bit;
// - metrics.json has the step-time figures, trajectory.csv keeps its columns;
// - one-line errors for keys that cannot hold.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "cli_helpers.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace compute_delay_test {
namespace {

namespace fs = std::filesystem;
using testing::csv_columns;
using testing::fresh_dir;
using testing::json_number;
using testing::read_text;
using testing::run_cli;
using testing::write_text;
using trackbench::testing::kSource;

constexpr double kWn = 87.715, kZeta = 0.04916;  // models/motor_paper_second_order.yaml
constexpr double kCommand = 5.0;                  // rad/s on both wheels, from t = 0
constexpr double kPeriod = 0.01;

// y/u = wn^2 / (s^2 + 2 zeta wn s + wn^2): the unit step response, by hand.
double step_response(double t) {
  if (t <= 0.0) return 0.0;
  const double sigma = kZeta * kWn, wd = kWn * std::sqrt(1.0 - kZeta * kZeta);
  return 1.0 - std::exp(-sigma * t) * (std::cos(wd * t) + sigma / wd * std::sin(wd * t));
}

std::string scenario(const fs::path& dir) {
  return write_text(dir / "delay.yaml", "name: delay\nduration_s: 0.3\n"
                                        "motor: {model: " + kSource + "/models/motor_paper_second_order.yaml}\n"
                                        "plant: {model: kinematic}\n"
                                        "inner_loop: {name: none}\n"
                                        "reference: {type: line, start: [0, 0], heading_rad: 0, speed_mps: 0.0}\n"
                                        "controller: {name: open_loop, mode: wheel_speeds, schedule: [[0, 5, 5]]}\n");
}

struct DelayRun {
  testing::CliResult cli;
  testing::CsvColumns csv;
  std::string csv_text, metrics;
};

DelayRun run_delay(const std::string& name, const std::string& sets) {
  const fs::path dir = fresh_dir("compute_delay_" + name);
  DelayRun r;
  r.cli = run_cli("run " + scenario(dir) + " --out " + (dir / "out").string() + " " + sets);
  r.csv_text = read_text(dir / "out" / "trajectory.csv");
  if (!r.csv_text.empty()) r.csv = csv_columns(r.csv_text);
  r.metrics = read_text(dir / "out" / "metrics.json");
  return r;
}

// The largest |wl(k) - 5 s(kT - d)| over the run, and that both wheels agree.
double worst_gap(const DelayRun& r, double delay_s) {
  double worst = 0.0;
  const auto& wl = r.csv.at("wl");
  const auto& wr = r.csv.at("wr");
  for (std::size_t k = 0; k < wl.size(); ++k) {
    EXPECT_EQ(wl[k], wr[k]) << k;
    worst = std::max(worst, std::abs(wl[k] - kCommand * step_response(static_cast<double>(k) * kPeriod - delay_s)));
  }
  return worst;
}

TEST(ComputeDelay, NoDelayFollowsTheStepResponseAtTheTicks) {
  const DelayRun r = run_delay("none", "");
  ASSERT_EQ(r.cli.exit_code, 0) << r.cli.output;
  ASSERT_EQ(r.csv.at("wl").size(), 30u);
  // The zero-order hold of the exact continuous model meets the step response at the samples; the
  // gap is the matrix exponential's rounding (the response peaks near 5 * 1.86).
  EXPECT_LT(worst_gap(r, 0.0), 1e-9);
  EXPECT_GT(r.csv.at("wl")[1], 0.5);  // the motor moved within the first period
}

TEST(ComputeDelay, AFixedSevenMillisecondDelayHoldsTheEarlierCommandForSevenMilliseconds) {
  const DelayRun r = run_delay("7ms", "--set control.compute_delay=fixed --set control.compute_delay_s=0.007");
  ASSERT_EQ(r.cli.exit_code, 0) << r.cli.output;
  // The command issued at t = 0 takes effect at 7 ms: rest (the input before the first command
  // is zero) for 7 ms, then the step. Every tick's speed is the step response 7 ms later.
  EXPECT_LT(worst_gap(r, 0.007), 1e-9);
  // And it is a different run from the undelayed one (the figures differ by far more than the
  // tolerance): at tick 1, s(3 ms) against s(10 ms).
  EXPECT_NEAR(r.csv.at("wl")[1], kCommand * step_response(0.003), 1e-9);
  EXPECT_GT(std::abs(kCommand * step_response(0.010) - kCommand * step_response(0.003)), 1.0);
}

TEST(ComputeDelay, ADelayLongerThanThePeriodTakesEffectInALaterTick) {
  const DelayRun r = run_delay("17ms", "--set control.compute_delay=fixed --set control.compute_delay_s=0.017");
  ASSERT_EQ(r.cli.exit_code, 0) << r.cli.output;
  EXPECT_EQ(r.csv.at("wl")[1], 0.0);  // nothing reached the motor in the first period
  EXPECT_LT(worst_gap(r, 0.017), 1e-9);
}

TEST(ComputeDelay, TwoWholePeriodsAreTheUndelayedRunTwoTicksLaterBitForBit) {
  const DelayRun plain = run_delay("plain", "");
  const DelayRun late = run_delay("20ms", "--set control.compute_delay=fixed --set control.compute_delay_s=0.02");
  ASSERT_EQ(late.cli.exit_code, 0) << late.cli.output;
  const auto& a = plain.csv.at("wl");
  const auto& b = late.csv.at("wl");
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(b[0], 0.0);
  EXPECT_EQ(b[1], 0.0);
  for (std::size_t k = 2; k < b.size(); ++k) EXPECT_EQ(b[k], a[k - 2]) << k;
}

TEST(ComputeDelay, TheSameFixedDelayGivesTheSameBytes) {
  const std::string sets = "--set control.compute_delay=fixed --set control.compute_delay_s=0.0043";
  const DelayRun a = run_delay("same_a", sets), b = run_delay("same_b", sets);
  ASSERT_EQ(a.cli.exit_code, 0) << a.cli.output;
  EXPECT_EQ(a.csv_text, b.csv_text);
}

TEST(ComputeDelay, StepTimesAreInMetricsJsonAndNotInTheTrajectory) {
  const DelayRun r = run_delay("measured", "--set control.compute_delay=measured");
  ASSERT_EQ(r.cli.exit_code, 0) << r.cli.output;
  const double p50 = json_number(r.metrics, "step_time_p50_s"), p99 = json_number(r.metrics, "step_time_p99_s"),
               max = json_number(r.metrics, "step_time_max_s"), misses = json_number(r.metrics, "step_deadline_misses");
  EXPECT_GT(p50, 0.0);
  EXPECT_LE(p50, p99);
  EXPECT_LE(p99, max);
  EXPECT_GE(misses, 0.0);
  EXPECT_EQ(misses, std::floor(misses));
  EXPECT_LE(misses, 30.0);
  // The columns of trajectory.csv stay the 23 documented ones: no wall-clock column.
  EXPECT_EQ(r.csv.size(), 23u);
  EXPECT_EQ(r.csv.count("step_time_s"), 0u);
  // A measured delay is the step's own time: an open-loop step takes far less than a period, so
  // the speed at each tick lies within a nanosecond-scale shift of the undelayed response. The
  // response's slope is at most about 5 * wn = 440 rad/s^2; 1 ms of delay would move it 0.44.
  EXPECT_LT(worst_gap(r, 0.0), 440.0 * max + 1e-9);
}

TEST(ComputeDelay, KeysThatCannotHoldAreRefusedInOneLine) {
  const DelayRun no_delay = run_delay("no_s", "--set control.compute_delay=fixed");
  EXPECT_EQ(no_delay.cli.exit_code, 2);
  EXPECT_NE(no_delay.cli.output.find("control.compute_delay_s: is needed with compute_delay: fixed"), std::string::npos)
      << no_delay.cli.output;
  const DelayRun unread = run_delay("unread", "--set control.compute_delay_s=0.007");
  EXPECT_EQ(unread.cli.exit_code, 2);
  EXPECT_NE(unread.cli.output.find("control.compute_delay_s: is only read with compute_delay: fixed"), std::string::npos)
      << unread.cli.output;
  const DelayRun negative = run_delay("neg", "--set control.compute_delay=fixed --set control.compute_delay_s=-0.001");
  EXPECT_EQ(negative.cli.exit_code, 2);
  EXPECT_NE(negative.cli.output.find("control.compute_delay_s"), std::string::npos) << negative.cli.output;
  const DelayRun mode = run_delay("mode", "--set control.compute_delay=sometimes");
  EXPECT_EQ(mode.cli.exit_code, 2);
  EXPECT_NE(mode.cli.output.find("control.compute_delay"), std::string::npos) << mode.cli.output;
  // A motor with a negative real pole is no sample of a continuous one: nothing to switch inside.
  const DelayRun pole = run_delay("pole", "--set control.compute_delay=fixed --set control.compute_delay_s=0.005 "
                               "--set motor.model=" + kSource + "/models/motor_paper.yaml "
                               "--set 'motor.G=[[-0.5]]' --set 'motor.H=[1.5]' --set 'motor.C=[1]' --set motor.D=0");
  EXPECT_EQ(pole.cli.exit_code, 2);
  EXPECT_NE(pole.cli.output.find("control.compute_delay: needs the motor between its samples"), std::string::npos)
      << pole.cli.output;
  for (const DelayRun* r : {&no_delay, &unread, &negative, &mode, &pole})
    EXPECT_EQ(std::count(r->cli.output.begin(), r->cli.output.end(), '\n'), 1) << r->cli.output;
}

}  // namespace
}  // namespace compute_delay_test
}  // namespace trackbench
