// mpc_ltv against hand-derived properties: its closed-form discretisation against the Van Loan
// exponential; without active limits its first input is the finite-horizon LQR of the same weights
// (a Riccati recursion written here); that gain tends to the DARE's as N grows; with the limits
// active every command respects them; a failed QP falls back and is counted.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "controllers/mpc_common.h"
#include "controllers/mpc_ltv.h"
#include "core/kinematics.h"
#include "core/trajectory.h"
#include "mpc_harness.h"

namespace trackbench {
namespace {

using testing::finite_horizon_gain;
using testing::observe;
using testing::pose_at_error;
using testing::stage_twists;

constexpr double kLtvInf = std::numeric_limits<double>::infinity();

ControllerSetup ltv_setup(double dt) {
  ControllerSetup s;
  s.period_s = dt;
  s.geometry = DiffDriveGeometry{};
  return s;
}

MpcLtvParams ltv_unconstrained(int N, bool dare) {
  MpcLtvParams p;
  p.horizon = N;
  p.weights.terminal_dare = dare;
  p.limits.max_wheel_speed_radps = kLtvInf;
  p.limits.max_wheel_accel_radps2 = kLtvInf;
  return p;
}

// The deviation of a wheel-speed command from stage 0's feedforward (the mean of the reference's
// twists at t and t + dt).
Eigen::Vector2d ltv_deviation(const Command& c, const Observation& obs, const DiffDriveGeometry& g) {
  EXPECT_EQ(c.kind, Command::Kind::kWheelSpeeds);
  const Twist2 t = forward_kinematics(g, c.wheels);
  const Twist2 ff = stage_twists(obs, 1)[0];
  return {t.v - ff.v, t.omega - ff.omega};
}

TEST(MpcLtv, ClosedFormDiscretisationIsTheZeroOrderHold) {
  // Both branches of the ratios (|omega dt| below and above 0.1), omega = 0, reverse and fast turns.
  const double cases[][3] = {{0.2, 0.0, 0.01}, {0.15, 0.3, 0.01}, {-0.3, 1.2, 0.05}, {0.5, -4.0, 0.1},
                             {0.2, 9.0, 0.02}, {0.1, 2e-7, 0.01}, {0.0, 1.0, 0.2}, {0.4, 0.99, 0.1}};
  for (const auto& c : cases) {
    const ContinuousLinearSystem m = tracking_error_model(c[0], c[1]);
    const DiscreteLinearSystem d = zoh_discretize(m.A, m.B, c[2]);
    const mpc::ErrorStep st = mpc::error_model_step(c[0], c[1], c[2]);
    EXPECT_LT((st.A - d.A).cwiseAbs().maxCoeff(), 1e-14) << c[0] << " " << c[1] << " " << c[2];
    EXPECT_LT((st.B - d.B).cwiseAbs().maxCoeff(), 1e-14) << c[0] << " " << c[1] << " " << c[2];
  }
}

TEST(MpcLtv, UnconstrainedFirstInputIsTheFiniteHorizonLqr) {
  // A figure eight (the twist changes along the horizon: a time-varying model), the robot off the
  // reference in all three errors; closed loop for 30 ticks so warm starts are exercised too. Each
  // tick the first input must be -K_0 e_0 of the Riccati recursion on the same stages, to 1e-9.
  FigureEightParams f;
  f.period_s = 20.0;
  const auto eight = make_figure_eight(f);
  const double dt = 0.02;
  const ControllerSetup setup = ltv_setup(dt);
  const Eigen::Matrix3d Q = mpc::Weights{}.q.asDiagonal();
  const Eigen::Matrix2d R = mpc::Weights{}.r.asDiagonal();
  for (const bool dare : {false, true}) {
    for (const int N : {1, 7, 20}) {
      MpcLtvController c(ltv_unconstrained(N, dare), setup);
      Pose2 pose = pose_at_error(eight->sample(1.0).pose, Eigen::Vector3d(0.05, -0.08, 0.2));
      for (int tick = 0; tick < 30; ++tick) {
        const double t = 1.0 + tick * dt;
        const Observation obs = observe(*eight, t, pose, {}, N, dt);
        if (tick == 0) c.reset(obs);
        const Command cmd = c.step(obs);
        const std::vector<Twist2> tw = stage_twists(obs, N);
        Eigen::MatrixXd Qf = mpc::Weights{}.qf_scale * Q;
        if (dare) {  // at the last stage's twist, from the Van Loan model
          const ContinuousLinearSystem m = tracking_error_model(tw.back().v, tw.back().omega);
          const DiscreteLinearSystem d = zoh_discretize(m.A, m.B, dt);
          Qf = solve_dare(d.A, d.B, Q, R).S;
        }
        const Eigen::MatrixXd K = finite_horizon_gain(tw, dt, Q, R, Qf);
        const Pose2& r = obs.reference.pose;
        const double cr = std::cos(r.theta), sr = std::sin(r.theta);
        const Eigen::Vector3d e(cr * (pose.x - r.x) + sr * (pose.y - r.y), -sr * (pose.x - r.x) + cr * (pose.y - r.y),
                                wrap_angle(pose.theta - r.theta));
        const Eigen::Vector2d expected = -K * e;
        const Eigen::Vector2d got = ltv_deviation(cmd, obs, setup.geometry);
        ASSERT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-9)
            << "N " << N << " dare " << dare << " tick " << tick << ": " << got.transpose() << " vs "
            << expected.transpose();
        ASSERT_EQ(c.last_result().status, solvers::QpStatus::solved);
        pose = integrate_unicycle(pose, forward_kinematics(setup.geometry, cmd.wheels), dt);
      }
      EXPECT_EQ(c.qp_failures(), 0);
    }
  }
}

// The first-step gain of the controller, column by column: unconstrained, u_0 is linear in e_0.
Eigen::MatrixXd ltv_probed_gain(const MpcLtvParams& p, const ControllerSetup& setup, const Trajectory& traj) {
  Eigen::MatrixXd K(2, 3);
  for (int i = 0; i < 3; ++i) {
    MpcLtvController c(p, setup);
    const ReferenceSample ref = traj.sample(0.0);
    const Observation obs =
        observe(traj, 0.0, pose_at_error(ref.pose, Eigen::Vector3d::Unit(i)), {}, p.horizon, setup.period_s);
    c.reset(obs);
    K.col(i) = -ltv_deviation(c.step(obs), obs, setup.geometry);
  }
  return K;
}

TEST(MpcLtv, FirstStepGainTendsToTheDareGainAsTheHorizonGrows) {
  // A straight line at constant v_r: the model is time invariant, and the Riccati recursion from
  // Qf = qf_scale Q converges to the DARE's S, the gap shrinking about as rho^(2N), rho the
  // spectral radius of the closed loop (0.93 here: 1e-10 at N = 160). With the DARE's S as the
  // terminal weight the recursion starts at its fixed point: every N gives the DARE gain.
  LineParams lp;
  lp.speed_mps = 0.2;
  const auto line = make_line(lp);
  const double dt = 0.1;
  const ControllerSetup setup = ltv_setup(dt);
  const mpc::ErrorStep st = mpc::error_model_step(0.2, 0.0, dt);
  const mpc::Weights w;
  const DareSolution dare = solve_dare(st.A, st.B, Eigen::Matrix3d(w.q.asDiagonal()), Eigen::Matrix2d(w.r.asDiagonal()));
  const double rho = spectral_radius(st.A - st.B * dare.K);
  double previous_gap = kLtvInf;
  for (const int N : {5, 10, 20, 40, 80, 160}) {
    const double gap = (ltv_probed_gain(ltv_unconstrained(N, false), setup, *line) - dare.K).norm() / dare.K.norm();
    const double gap_dare = (ltv_probed_gain(ltv_unconstrained(N, true), setup, *line) - dare.K).norm() / dare.K.norm();
    std::printf("N %3d: |K_N - K_dare| / |K_dare| = %.3e (scaled Qf), %.3e (DARE Qf); rho^(2N) = %.3e\n", N, gap,
                gap_dare, std::pow(rho, 2 * N));
    EXPECT_LT(gap, previous_gap) << N;
    EXPECT_LT(gap_dare, 1e-9) << N;
    previous_gap = gap;
  }
  EXPECT_LT(previous_gap, 1e-8);
}

TEST(MpcLtv, CommandsRespectActiveWheelSpeedAndAccelerationLimits) {
  // Started 0.5 m off a figure eight, turned away by 1 rad, wheels already spinning backwards:
  // the unconstrained plan would exceed both limits. Every command must be within them, the
  // first one counted from the measured wheel speeds, to 1e-9; and both limits must have been
  // reached (else the test proves nothing).
  FigureEightParams f;
  f.period_s = 30.0;
  const auto eight = make_figure_eight(f);
  const double dt = 0.01, w_max = 6.0, a_max = 20.0;
  const ControllerSetup setup = ltv_setup(dt);
  MpcLtvParams p;
  p.limits.max_wheel_speed_radps = w_max;
  p.limits.max_wheel_accel_radps2 = a_max;
  MpcLtvController c(p, setup);
  Pose2 pose = pose_at_error(eight->sample(0.0).pose, Eigen::Vector3d(-0.3, 0.4, 1.0));
  WheelSpeeds measured{-2.0, -1.0};
  Eigen::Vector2d prev(measured.left, measured.right);
  bool speed_hit = false, accel_hit = false;
  double final_error = 0.0;
  for (int tick = 0; tick < 3000; ++tick) {
    const double t = tick * dt;
    const Observation obs = observe(*eight, t, pose, measured, p.horizon, dt);
    if (tick == 0) c.reset(obs);
    const Command cmd = c.step(obs);
    const Eigen::Vector2d w(cmd.wheels.left, cmd.wheels.right);
    ASSERT_LE(w.cwiseAbs().maxCoeff(), w_max + 1e-9) << tick;
    ASSERT_LE((w - prev).cwiseAbs().maxCoeff(), a_max * dt + 1e-9) << tick;
    speed_hit = speed_hit || w.cwiseAbs().maxCoeff() > w_max - 1e-9;
    accel_hit = accel_hit || (w - prev).cwiseAbs().maxCoeff() > a_max * dt - 1e-9;
    prev = w;
    measured = cmd.wheels;
    pose = integrate_unicycle(pose, forward_kinematics(setup.geometry, cmd.wheels), dt);
    final_error = tracking_error(eight->sample(t + dt).pose, pose).norm;
  }
  EXPECT_TRUE(speed_hit);
  EXPECT_TRUE(accel_hit);
  EXPECT_EQ(c.qp_failures(), 0);
  // Once the limits let go the loop is the LQR's (time constant about 1.3 s): after 30 s the
  // 0.5 m start is gone but for the figure eight's curvature changes the model holds per stage.
  EXPECT_LT(final_error, 0.01);
}

TEST(MpcLtv, AFailedQpFallsBackToThePlanAndIsCounted) {
  // A NaN pose makes the QP's data NaN: bad_input. The command is the feedforward plus the
  // previous plan's deviation for this tick, finite and within the limits, and it is counted.
  LineParams lp;
  lp.speed_mps = 0.2;
  const auto line = make_line(lp);
  const double dt = 0.01;
  const ControllerSetup setup = ltv_setup(dt);
  MpcLtvParams p;
  p.limits.max_wheel_speed_radps = 10.0;
  MpcLtvController c(p, setup);
  Observation obs = observe(*line, 0.0, {0.0, 0.1, 0.0}, {}, p.horizon, dt);
  c.reset(obs);
  const Command first = c.step(obs);
  ASSERT_EQ(c.last_result().status, solvers::QpStatus::solved);
  const solvers::QpResult plan = c.last_result();
  obs = observe(*line, dt, {std::nan(""), 0.1, 0.0}, first.wheels, p.horizon, dt);
  const Command fallback = c.step(obs);
  EXPECT_NE(c.last_result().status, solvers::QpStatus::solved);
  EXPECT_EQ(c.qp_failures(), 1);
  const Eigen::Vector2d w_ref = mpc::wheels_from_twist(setup.geometry) * Eigen::Vector2d(0.2, 0.0);  // a line
  const Eigen::Vector2d expected = mpc::clip_to_limits(w_ref + plan.x.segment<2>(2),
                                                       Eigen::Vector2d(first.wheels.left, first.wheels.right),
                                                       p.limits, dt);
  EXPECT_DOUBLE_EQ(fallback.wheels.left, expected(0));
  EXPECT_DOUBLE_EQ(fallback.wheels.right, expected(1));
}

TEST(MpcLtv, AsksForItsHorizonAndWorksWithoutOne) {
  // preview_samples() is N; with an empty Observation::horizon (the board's case) the reference is
  // extended by its held twist, exact on a line: the same command as with the horizon given.
  LineParams lp;
  lp.speed_mps = 0.2;
  const auto line = make_line(lp);
  const ControllerSetup setup = ltv_setup(0.01);
  MpcLtvParams p;
  p.horizon = 15;
  MpcLtvController a(p, setup), b(p, setup);
  EXPECT_EQ(a.preview_samples(), 15);
  Observation full = observe(*line, 0.0, {0.0, 0.1, 0.1}, {}, 15, 0.01);
  Observation none = full;
  none.horizon.clear();
  a.reset(full);
  b.reset(none);
  const Command ca = a.step(full), cb = b.step(none);
  EXPECT_NEAR(ca.wheels.left, cb.wheels.left, 1e-12);
  EXPECT_NEAR(ca.wheels.right, cb.wheels.right, 1e-12);
}

}  // namespace
}  // namespace trackbench
