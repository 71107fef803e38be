// Sensor noise and pushes: seeded, physical, and recovered from.
#include <gtest/gtest.h>

#include <cmath>

#include "cli_helpers.h"
#include "core/noise.h"
#include "sim/scenario.h"
#include "sim/simulation.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

using testing::fresh_dir;
using testing::read_text;
using testing::run_cli;

using trackbench::testing::kScenarios;

TEST(Noise, NormalDeviatesHaveZeroMeanAndUnitSpread) {
  // 200000 draws: the sample mean has a standard error of 1/sqrt(n) = 0.0022 (bound 4.5 of
  // them), the sample variance one of sqrt(2/n) = 0.0032 (bound 4 of them).
  NoiseSource noise(42);
  const int n = 200000;
  double sum = 0.0, sum_sq = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = noise.normal();
    sum += x;
    sum_sq += x * x;
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(sum_sq / n - mean * mean, 1.0, 0.013);
}

TEST(Noise, SameSeedGivesTheSameLogAndAnotherSeedAnother) {
  const auto a = fresh_dir("noise_a"), b = fresh_dir("noise_b"), c = fresh_dir("noise_c");
  const std::string common = kScenarios + "paper/circle_lqr.yaml --quiet --set duration_s=5 --set noise.pose_xy_std_m=0.01";
  ASSERT_EQ(run_cli("run " + common + " --out " + a.string()).exit_code, 0);
  ASSERT_EQ(run_cli("run " + common + " --out " + b.string()).exit_code, 0);
  ASSERT_EQ(run_cli("run " + common + " --set seed=2 --out " + c.string()).exit_code, 0);
  EXPECT_EQ(read_text(a / "trajectory.csv"), read_text(b / "trajectory.csv"));
  EXPECT_NE(read_text(a / "trajectory.csv"), read_text(c / "trajectory.csv"));
}

TEST(Noise, PolarOnThePaperCircleStaysNearItsLagWithCentimetreNoise) {
  // 1 cm on x and y, 0.01 rad on the heading, 0.05 rad/s on the wheels: the law's lag of
  // v_r / k_rho = 0.157 m (tests/sim/paper_table1_test.cpp) may grow by the noise's own size,
  // a few of its standard deviations filtered by the slow loop: bound 0.157 + 0.02 m.
  const Scenario sc = load_scenario(kScenarios + "paper/circle_polar.yaml",
                                    {{"noise.pose_xy_std_m", "0.01"},
                                     {"noise.pose_theta_std_rad", "0.01"},
                                     {"noise.wheel_speed_std_radps", "0.05"}});
  Simulation sim(sc);
  double worst = 0.0;
  while (!sim.done()) worst = std::max(worst, sim.tick().error.norm);
  EXPECT_LT(worst, 0.157 + 0.02);
  EXPECT_GT(worst, 0.15);
}

double peak_error_after_push(double force_N, double* final_error) {
  // Kanayama on the line at 0.2 m/s, pushed sideways for 0.3 s at t = 10 s.
  const Scenario sc = load_scenario(kScenarios + "line.yaml", {{"disturbance.push_start_s", "10"},
                                                               {"disturbance.push_duration_s", "0.3"},
                                                               {"disturbance.push_force_N", "[0, " + std::to_string(force_N) + "]"}},
                                    "kanayama");
  Simulation sim(sc);
  double peak = 0.0;
  TickRecord r;
  while (!sim.done()) {
    r = sim.tick();
    if (r.t >= 10.0) peak = std::max(peak, r.error.norm);
  }
  *final_error = r.error.norm;
  return peak;
}

TEST(Disturbance, ASidewaysPushBelowTheFrictionLimitDoesNotMoveTheRobot) {
  // Lateral friction holds up to mu m g = 1.0 * 2.95 kg * 9.81 m/s^2 = 28.9 N: 10 N moves
  // nothing sideways.
  double final_error = 0.0;
  EXPECT_LT(peak_error_after_push(10.0, &final_error), 0.001);
}

TEST(Disturbance, ASidewaysPushAboveTheFrictionLimitIsRecoveredFrom) {
  // 40 N for 0.3 s slides the robot off the line; the controller brings it back by the end.
  double final_error = 0.0;
  EXPECT_GT(peak_error_after_push(40.0, &final_error), 0.05);
  EXPECT_LT(final_error, 0.01);
}

}  // namespace
}  // namespace trackbench
