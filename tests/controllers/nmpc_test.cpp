// nmpc against hand-derived properties: the exact arc and its Jacobians; the real-time iteration
// repeated at one observation converges (to the problem's KKT point: tests/controllers/
// nmpc_ipopt_test.cpp compares that point with Ipopt's); over consecutive ticks RTI stays close to
// the converged-per-tick controller; with the limits active every command respects them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "controllers/mpc_common.h"
#include "controllers/nmpc.h"
#include "core/kinematics.h"
#include "core/trajectory.h"
#include "mpc_harness.h"

namespace trackbench {
namespace {

using testing::observe;
using testing::pose_at_error;

ControllerSetup nmpc_setup(double dt) {
  ControllerSetup s;
  s.period_s = dt;
  return s;
}

TEST(Nmpc, ArcStepIsTheExactArcAndItsJacobiansTheDerivatives) {
  // next against the closed form; A and B against central differences (step 1e-6: error
  // about h^2 |F'''| + eps |F| / h, below 1e-8 here), |omega dt| on both sides of 0.1.
  const double cases[][6] = {{0.1, -0.2, 0.3, 0.2, 0.0, 0.01}, {1.0, 2.0, -2.5, 0.3, 0.5, 0.02},
                             {0.0, 0.0, 3.1, -0.4, 4.0, 0.05}, {0.5, 0.5, 1.0, 0.25, 2e-5, 0.1},
                             {-1.0, 0.3, -0.7, 0.6, -9.0, 0.1}};
  for (const auto& c : cases) {
    const Eigen::Vector3d x(c[0], c[1], c[2]);
    const Eigen::Vector2d u(c[3], c[4]);
    const double dt = c[5];
    const mpc::ArcStep st = mpc::arc_step(x, u, dt);
    // The arc x + (v / omega) (sin(th + omega dt) - sin th), ... in long double (its cancellation
    // at small omega costs |v / omega| eps_ld: below 1e-13 for these cases).
    const long double v = u(0), w = u(1), th = x(2), T = dt;
    const long double ex = w == 0 ? x(0) + v * T * std::cos(th) : x(0) + v / w * (std::sin(th + w * T) - std::sin(th));
    const long double ey = w == 0 ? x(1) + v * T * std::sin(th) : x(1) - v / w * (std::cos(th + w * T) - std::cos(th));
    EXPECT_NEAR(st.next(0), static_cast<double>(ex), 1e-13);
    EXPECT_NEAR(st.next(1), static_cast<double>(ey), 1e-13);
    EXPECT_NEAR(st.next(2), x(2) + u(1) * dt, 1e-15);
    const double h = 1e-6;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d dx = h * Eigen::Vector3d::Unit(j);
      const Eigen::Vector3d fd = (mpc::arc_step(x + dx, u, dt).next - mpc::arc_step(x - dx, u, dt).next) / (2 * h);
      EXPECT_LT((fd - st.A.col(j)).cwiseAbs().maxCoeff(), 1e-8) << j;
    }
    for (int j = 0; j < 2; ++j) {
      const Eigen::Vector2d du = h * Eigen::Vector2d::Unit(j);
      const Eigen::Vector3d fd = (mpc::arc_step(x, u + du, dt).next - mpc::arc_step(x, u - du, dt).next) / (2 * h);
      EXPECT_LT((fd - st.B.col(j)).cwiseAbs().maxCoeff(), 1e-8) << j;
    }
  }
}

NmpcParams nmpc_limited(double w_max, double a_max) {
  NmpcParams p;
  p.limits.max_wheel_speed_radps = w_max;
  p.limits.max_wheel_accel_radps2 = a_max;
  return p;
}

TEST(Nmpc, IteratedAtOneObservationTheStepsConverge) {
  // Gauss-Newton on a problem whose residuals vanish at the optimum up to the weights' trade-off
  // converges linearly; the steps must fall below 1e-10 within 30 iterations and the cost must not
  // rise from one iteration to the next after the first (a full step from the feedforward guess).
  FigureEightParams f;
  f.period_s = 20.0;
  const auto eight = make_figure_eight(f);
  const double dt = 0.02;
  NmpcController c(nmpc_limited(8.0, 50.0), nmpc_setup(dt));
  const Observation obs = observe(*eight, 2.0, pose_at_error(eight->sample(2.0).pose, {0.1, -0.15, 0.4}), {}, 20, dt);
  c.reset(obs);
  double step = 0.0, cost = std::numeric_limits<double>::infinity();
  int it = 0;
  for (; it < 30; ++it) {
    step = c.iterate(obs);
    const double J = c.cost(obs);
    std::printf("iteration %2d: step %.3e, cost %.12f\n", it, step, J);
    if (it > 0) {
      EXPECT_LE(J, cost + 1e-12) << it;
    }
    cost = J;
    if (step < 1e-10) break;
  }
  EXPECT_LT(step, 1e-10);
  EXPECT_EQ(c.qp_failures(), 0);
}

// Far off a figure eight with the wheels spinning backwards (as mpc_ltv's test); returns the QP
// failures. Every command within the limits, both reached, and the error gone after 20 s.
int nmpc_limits_run(const WheelSpeeds& start_wheels) {
  FigureEightParams f;
  f.period_s = 30.0;
  const auto eight = make_figure_eight(f);
  const double dt = 0.01, w_max = 6.0, a_max = 20.0;
  const ControllerSetup setup = nmpc_setup(dt);
  NmpcController c(nmpc_limited(w_max, a_max), setup);
  Pose2 pose = pose_at_error(eight->sample(0.0).pose, Eigen::Vector3d(-0.3, 0.4, 1.0));
  WheelSpeeds measured = start_wheels;
  Eigen::Vector2d prev(measured.left, measured.right);
  bool speed_hit = false, accel_hit = false;
  double final_error = 0.0, late_error = 0.0;
  for (int tick = 0; tick < 3000; ++tick) {
    const double t = tick * dt;
    const Observation obs = observe(*eight, t, pose, measured, 20, dt);
    if (tick == 0) c.reset(obs);
    const int failures = c.qp_failures();
    const Command cmd = c.step(obs);
    if (c.qp_failures() != failures) std::printf("tick %d: %s\n", tick, c.last_result().message.c_str());
    const Eigen::Vector2d w(cmd.wheels.left, cmd.wheels.right);
    EXPECT_LE(w.cwiseAbs().maxCoeff(), w_max + 1e-9) << tick;
    EXPECT_LE((w - prev).cwiseAbs().maxCoeff(), a_max * dt + 1e-9) << tick;
    speed_hit = speed_hit || w.cwiseAbs().maxCoeff() > w_max - 1e-9;
    accel_hit = accel_hit || (w - prev).cwiseAbs().maxCoeff() > a_max * dt - 1e-9;
    prev = w;
    measured = cmd.wheels;
    pose = integrate_unicycle(pose, forward_kinematics(setup.geometry, cmd.wheels), dt);
    final_error = tracking_error(eight->sample(t + dt).pose, pose).norm;
    if (t >= 20.0) late_error = std::max(late_error, final_error);
  }
  EXPECT_TRUE(speed_hit);
  EXPECT_TRUE(accel_hit);
  std::printf("QP failures %d, inexact solves %d of 3000\n", c.qp_failures(), c.qp_inexact());
  // The plant is the model (the exact arc) and the limits let go after about 12 s: what is left from
  // 20 s on is the midpoint feedforward's bias, omega_r'' dt^2 / 12 ~ 1e-5 rad/s here, which the
  // feedback (time constant ~1.3 s at 0.1-0.2 m/s) turns into well under 1e-5 m.
  EXPECT_LT(late_error, 1e-5);
  (void)final_error;
  return c.qp_failures();
}

TEST(Nmpc, CommandsRespectActiveWheelSpeedAndAccelerationLimits) { EXPECT_EQ(nmpc_limits_run({-2.03, -1.07}), 0); }

TEST(Nmpc, DegenerateQpsFallBackWithinTheLimits) {
  // From -2 rad/s the ramp at 0.2 rad/s per tick lands exactly on 6 rad/s after 40 ticks: at the
  // optimum every bound and every rate row is active, where the solver's interior point can stall
  // at its iteration limit (docs/controllers.md). Those ticks fall back on the shifted plan; the
  // limits and the convergence must hold all the same, and the failures be counted.
  const int failures = nmpc_limits_run({-2.0, -1.0});
  std::printf("degenerate start: %d QP failures\n", failures);
  // The fallback did run (8 of 3,000 ticks when written). When this fails, the solver handles the
  // case now: drop this line, the rest of the test stands.
  EXPECT_GT(failures, 0);
}

}  // namespace
}  // namespace trackbench

namespace trackbench {
namespace {

// The closed loop on the exact arc from an offset, its cost sum_t e'Qe + du'R du (du from the
// stage-0 feedforward), and the commands.
struct NmpcLoop {
  double cost = 0.0;
  std::vector<Eigen::Vector2d> commands;
};
NmpcLoop nmpc_closed_loop(int sqp_iterations, int ticks) {
  FigureEightParams f;
  f.period_s = 20.0;
  const auto eight = make_figure_eight(f);
  const double dt = 0.02;
  NmpcParams p;
  p.sqp_iterations = sqp_iterations;
  p.limits.max_wheel_speed_radps = 8.0;
  p.limits.max_wheel_accel_radps2 = 50.0;
  const ControllerSetup setup = nmpc_setup(dt);
  NmpcController c(p, setup);
  Pose2 pose = pose_at_error(eight->sample(0.0).pose, {0.1, -0.15, 0.4});
  WheelSpeeds measured{};
  NmpcLoop out;
  const Eigen::Matrix3d Q = p.weights.q.asDiagonal();
  const Eigen::Matrix2d R = p.weights.r.asDiagonal();
  for (int tick = 0; tick < ticks; ++tick) {
    const double t = tick * dt;
    const Observation obs = observe(*eight, t, pose, measured, p.horizon, dt);
    if (tick == 0) c.reset(obs);
    const Command cmd = c.step(obs);
    const Twist2 u = forward_kinematics(setup.geometry, cmd.wheels);
    const Twist2 ff = testing::stage_twists(obs, 1)[0];
    const Eigen::Vector2d du(u.v - ff.v, u.omega - ff.omega);
    const Eigen::Vector3d e = mpc::reference_frame_error(pose, obs.reference.pose);
    out.cost += e.dot(Q * e) + du.dot(R * du);
    out.commands.emplace_back(cmd.wheels.left, cmd.wheels.right);
    measured = cmd.wheels;
    pose = integrate_unicycle(pose, u, dt);
  }
  EXPECT_EQ(c.qp_failures(), 0);
  return out;
}

TEST(Nmpc, RealTimeIterationTracksTheConvergedControllerInClosedLoop) {
  // RTI does one Gauss-Newton step per tick from the shifted plan; the converged controller
  // iterates each tick to a step below 1e-10. RTI's error at a tick is what one Newton-type step
  // leaves of the change since the last tick (the shift's mismatch, quadratic in it), so its
  // commands approach the converged controller's as the transient dies: the gap over the last
  // quarter must be far below that over the first ticks, and the closed-loop cost within 1 %.
  const int ticks = 400;
  const NmpcLoop rti = nmpc_closed_loop(1, ticks), converged = nmpc_closed_loop(50, ticks);
  double early = 0.0, late = 0.0;
  for (int k = 0; k < ticks; ++k) {
    const double gap = (rti.commands[k] - converged.commands[k]).cwiseAbs().maxCoeff();
    if (k < 20) early = std::max(early, gap);
    if (k >= 3 * ticks / 4) late = std::max(late, gap);
  }
  std::printf("RTI vs converged: command gap %.3e rad/s (first 20 ticks), %.3e (last quarter); cost %.9f vs %.9f\n",
              early, late, rti.cost, converged.cost);
  EXPECT_LT(late, 1e-3 * early);
  EXPECT_LT(std::abs(rti.cost - converged.cost), 0.01 * converged.cost);
}

}  // namespace
}  // namespace trackbench
