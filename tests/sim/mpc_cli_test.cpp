// The predictive controllers through `trackbench run` on scenarios/line.yaml (the physics, the
// lqr_servo inner loop): every commanded wheel speed within the plan's limits, and from the 0.2 m
// start the error decays at the rate of the infinite-horizon LQR the unconstrained MPC is (terminal
// weight: the DARE's S; on a line the model is time invariant); bad gains give one-line errors.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

#include "controllers/lqr_design.h"
#include "controllers/riccati.h"
#include "tests/sim/cli_helpers.h"

namespace trackbench {
namespace {

using testing::csv_columns;
using testing::fresh_dir;
using testing::read_text;
using testing::run_cli;
using testing::tick_at;

const std::string kLine = trackbench::testing::source_dir() + "/scenarios/line.yaml";

// The slowest closed-loop time constant of the DARE LQR on the linearised error at (v_r, 0),
// period dt, Q = diag(q), R = diag(r): -dt / ln(max |eig(A - B K)|).
double lqr_time_constant(double v_r, double dt, const Eigen::Vector3d& q, const Eigen::Vector2d& r) {
  const ContinuousLinearSystem c = tracking_error_model(v_r, 0.0);
  const DiscreteLinearSystem d = zoh_discretize(c.A, c.B, dt);
  const DareSolution s = solve_dare(d.A, d.B, Eigen::MatrixXd(q.asDiagonal()), Eigen::MatrixXd(r.asDiagonal()));
  return -dt / std::log(spectral_radius(d.A - d.B * s.K));
}

void check_line_run(const std::string& controller) {
  // line.yaml: 0.2 m/s along x, start 0.2 m to the side, 20 s at 10 ms. The plan's limits are
  // tightened so that both act at the start: 7 rad/s (the unconstrained turn-in asks for 7.9) and
  // 50 rad/s^2 (0.5 rad/s per tick; the first command jumps from rest to the feedforward 3.3 rad/s).
  const auto dir = fresh_dir("mpc_cli_" + controller);
  const double w_max = 7.0, step = 50.0 * 0.01;
  const auto r = run_cli("run " + kLine + " --entry lqr_tracking --quiet --out " + dir.string() +
                         " --set controller.name=" + controller + " --set controller.max_wheel_speed_radps=7");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto c = csv_columns(read_text(dir / "trajectory.csv"));
  const auto& wl = c.at("wl_cmd");
  const auto& wr = c.at("wr_cmd");
  bool speed_hit = false, accel_hit = false;
  for (std::size_t k = 0; k < wl.size(); ++k) {
    // The first command is counted from the wheel speeds measured at tick 0.
    const double pl = k == 0 ? c.at("wl")[0] : wl[k - 1], pr = k == 0 ? c.at("wr")[0] : wr[k - 1];
    ASSERT_LE(std::max(std::abs(wl[k]), std::abs(wr[k])), w_max + 1e-9) << controller << " tick " << k;
    ASSERT_LE(std::max(std::abs(wl[k] - pl), std::abs(wr[k] - pr)), step + 1e-9) << controller << " tick " << k;
    speed_hit = speed_hit || std::max(std::abs(wl[k]), std::abs(wr[k])) > w_max - 1e-9;
    accel_hit = accel_hit || std::max(std::abs(wl[k] - pl), std::abs(wr[k] - pr)) > step - 1e-9;
  }
  EXPECT_TRUE(speed_hit) << controller;
  EXPECT_TRUE(accel_hit) << controller;

  // Once the limits let go (the turn-in is over by 2 s) the loop is linear about the line and its
  // slowest mode is the LQR's: e_norm decays as exp(-t / tau). Measured between 8 s and 16 s (the
  // error falls from about 1 mm to 2 um, far above the physics' noise and below any nonlinearity);
  // within 10 %: the motors and the servo, which the model does not see, lag by a fraction of tau.
  const double tau = lqr_time_constant(0.2, 0.01, {10.0, 10.0, 1.0}, {1.0, 1.0});
  const auto& e = c.at("e_norm");
  const double e8 = e[tick_at(c, 8.0)], e16 = e[tick_at(c, 16.0)];
  const double measured_tau = 8.0 / std::log(e8 / e16);
  std::printf("%s: tau measured %.3f s, LQR %.3f s (e(8 s) = %.3g m, e(16 s) = %.3g m)\n", controller.c_str(),
              measured_tau, tau, e8, e16);
  EXPECT_NEAR(measured_tau, tau, 0.1 * tau) << controller;
}

TEST(MpcCli, MpcLtvOnTheLineKeepsItsLimitsAndDecaysAsItsLqr) { check_line_run("mpc_ltv"); }
// nmpc's problem has the same linearisation about the line: near it, the same decay.
TEST(MpcCli, NmpcOnTheLineKeepsItsLimitsAndDecaysAsItsLqr) { check_line_run("nmpc"); }

TEST(MpcCli, BadGainsAreOneLineErrorsNamingTheKey) {
  const std::pair<const char*, const char*> cases[] = {
      {"controller.horizon=0", "controller.horizon: expected a integer (in [1, 400]), got 0"},
      {"controller.q_y=-1", "controller.q_y: expected a number (>= 0), got -1"},
      {"controller.r_omega=0", "controller.r_omega: expected a number (> 0), got 0"},
      {"controller.q_theta=0", "controller.q_theta: must be > 0 with terminal: dare"},
      {"controller.max_wheel_accel_radps2=-5", "controller.max_wheel_accel_radps2: expected a number (> 0), got -5"},
  };
  {
    const auto r = run_cli("run " + kLine + " --entry lqr_tracking --quiet --set controller.name=nmpc --set controller.sqp_iterations=0");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("controller.sqp_iterations: expected a integer (in [1, 50]), got 0"), std::string::npos) << r.output;
  }
  for (const char* controller : {"mpc_ltv", "nmpc"}) {
    for (const auto& [set, message] : cases) {
      const auto r = run_cli("run " + kLine + " --entry lqr_tracking --quiet --set controller.name=" + controller +
                             " --set " + set);
      EXPECT_EQ(r.exit_code, 2) << controller << " " << set << ": " << r.output;
      EXPECT_NE(r.output.find(message), std::string::npos) << controller << " " << set << ": " << r.output;
      EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    }
  }
}

}  // namespace
}  // namespace trackbench
