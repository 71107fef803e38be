#include "controllers/polar.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/kinematics.h"
#include "kinematic_sim.h"

namespace trackbench {
namespace {

TEST(PolarCoordinates, WrapsBetaWhenTheTargetHeadingCrossesPi) {
  // Robot at the origin facing +x; target at (-1, 0.001) facing -pi + 0.01.
  // bearing = atan2(0.001, -1) = pi - 0.001 (to 1e-9), alpha = bearing - 0 = pi - 0.001,
  // beta = wrap(-pi + 0.01 - (pi - 0.001)) = wrap(-2 pi + 0.011) = 0.011 (unwrapped: -6.272).
  const PolarCoordinates pc = polar_coordinates({0.0, 0.0, 0.0}, {-1.0, 0.001, -M_PI + 0.01});
  EXPECT_NEAR(pc.alpha, M_PI - 0.001, 1e-9);
  EXPECT_NEAR(pc.beta, 0.011, 1e-9);
}

TEST(PolarLaw, GivesTheHandComputedCommand) {
  // Robot (0, 0, 0), target (1, 1) facing pi/2, gains of eq 30:
  // rho = sqrt(2) = 1.41421356, alpha = atan2(1, 1) - 0 = pi/4, beta = pi/2 - pi/4 = pi/4;
  // v = 0.2 sqrt(2) = 0.28284271 m/s, omega = (0.39 - 0.1) pi/4 = 0.22776547 rad/s.
  const PolarCoordinates pc = polar_coordinates({0.0, 0.0, 0.0}, {1.0, 1.0, M_PI / 2.0});
  const Twist2 cmd = polar_law(pc, PolarGains{}, false);
  EXPECT_NEAR(cmd.v, 0.28284271, 1e-8);
  EXPECT_NEAR(cmd.omega, 0.22776547, 1e-8);
}

TEST(PolarLaw, DrivesBackwardsToATargetBehindOnlyWhenReverseIsOn) {
  // Robot (0, 0, 0), target (-1, 0) facing 0: rho = 1, alpha = pi, beta = wrap(0 - pi) = pi.
  // reverse: alpha' = 0, beta' = wrap(2 pi) = 0, v = -0.2, omega = 0 (straight back).
  // forward: v = 0.2, omega = 0.39 pi - 0.1 pi = 0.29 pi = 0.91106187 (turn round).
  const PolarCoordinates pc = polar_coordinates({0.0, 0.0, 0.0}, {-1.0, 0.0, 0.0});
  const Twist2 back = polar_law(pc, PolarGains{}, true);
  EXPECT_NEAR(back.v, -0.2, 1e-12);
  EXPECT_NEAR(back.omega, 0.0, 1e-12);
  const Twist2 forward = polar_law(pc, PolarGains{}, false);
  EXPECT_NEAR(forward.v, 0.2, 1e-12);
  EXPECT_NEAR(forward.omega, 0.29 * M_PI, 1e-12);
}

// The kinematic closed loop of eq 24 (no motors): integrate_unicycle at 10 ms towards a fixed goal.
Pose2 drive_to(const Pose2& start, const Pose2& goal, const PolarGains& gains, double duration_s) {
  PolarController controller(gains, false);
  Observation obs;
  obs.reference.pose = goal;
  obs.preview = obs.reference;
  Pose2 pose = start;
  for (int k = 0; k < static_cast<int>(duration_s / 0.01); ++k) {
    obs.t = k * 0.01;
    obs.pose = pose;
    pose = integrate_unicycle(pose, controller.step(obs).twist, 0.01);
  }
  return pose;
}

TEST(PolarLaw, ClosedLoopConvergesToAFixedGoalPoseFromSeveralStarts) {
  const Pose2 goal{0.5, -0.3, 0.7};
  for (const Pose2& start : {Pose2{2.0, 1.0, 0.0}, Pose2{-1.5, 0.5, M_PI / 2.0}, Pose2{0.5, -2.0, -2.5},
                             Pose2{-1.0, -1.0, M_PI}}) {
    SCOPED_TRACE(std::to_string(start.x) + ", " + std::to_string(start.y) + ", " + std::to_string(start.theta));
    // The slowest closed-loop rate is k_rho = 0.2 1/s near the goal (rho' = -k_rho rho): 150 s is
    // 30 time constants, so 1 mm and 1 mrad are loose.
    const Pose2 end = drive_to(start, goal, PolarGains{}, 150.0);
    EXPECT_LT(std::hypot(end.x - goal.x, end.y - goal.y), 1e-3);
    EXPECT_LT(std::abs(wrap_angle(end.theta - goal.theta)), 1e-3);
  }
}

TEST(PolarEntry, RejectsPolarGainsThatBreakSiegwartStability) {
  const ControllerEntry e = polar_entry();
  ParamSet p = defaults_of(e.params);
  EXPECT_EQ(e.check(p), "");
  p.set("k_alpha", -0.39);
  EXPECT_EQ(e.check(p), "k_alpha: Siegwart's stability condition k_alpha - k_rho > 0 fails (-0.39 - 0.2)");
  p = defaults_of(e.params);
  p.set("k_alpha", 0.1);
  EXPECT_EQ(e.check(p), "k_alpha: Siegwart's stability condition k_alpha - k_rho > 0 fails (0.1 - 0.2)");
  p = defaults_of(e.params);
  p.set("k_beta", 0.1);
  EXPECT_EQ(e.check(p), "k_beta: Siegwart's stability condition k_beta < 0 fails (0.1)");
  p = defaults_of(e.params);
  p.set("k_rho", 0.0);
  EXPECT_EQ(e.check(p), "k_rho: Siegwart's stability condition k_rho > 0 fails (0)");
}

TEST(PolarLaw, WrongSignKAlphaBypassingTheCheckFailsToTrackThePaperCircle) {
  // The same run with the paper's gains stays within v_r / k_rho = 0.157 m (see tracking_test);
  // with k_alpha = -0.39 the heading loop is unstable and the robot leaves.
  const auto circle = make_circle(CircleParams{});
  testing::KinematicSimConfig cfg;
  cfg.start = {1.0, 0.0, 0.0};
  PolarController good(PolarGains{0.2, 0.39, -0.1}, false);
  PolarController broken(PolarGains{0.2, -0.39, -0.1}, false);
  EXPECT_LT(testing::run_kinematic(good, *circle, cfg).max_error_norm_m, 0.2);
  const testing::KinematicRun bad = testing::run_kinematic(broken, *circle, cfg);
  EXPECT_TRUE(!bad.finite || bad.max_error_norm_m > 10.0) << bad.max_error_norm_m;
}

}  // namespace
}  // namespace trackbench
