// regulated_pure_pursuit: each of Nav2's rules against its formula (controllers/regulated_pure_pursuit.h),
// then the controller in the kinematic closed loop.
#include <gtest/gtest.h>

#include <cmath>

#include "controllers/regulated_pure_pursuit.h"
#include "core/trajectory.h"
#include "kinematic_sim.h"

namespace trackbench {
namespace {

using RppParams = RegulatedPurePursuitParams;

TEST(RegulatedPurePursuit, LookaheadIsSpeedTimesTimeClampedToItsBounds) {
  RppParams p;  // lookahead_time 1.5 s, clamp [0.3, 0.9] m
  EXPECT_DOUBLE_EQ(rpp_lookahead_distance(0.4, p), 0.4 * 1.5);  // inside the clamp
  EXPECT_DOUBLE_EQ(rpp_lookahead_distance(-0.4, p), 0.4 * 1.5);  // |v|: driving backwards too
  EXPECT_DOUBLE_EQ(rpp_lookahead_distance(0.1, p), 0.3);         // 0.15 m below the minimum
  EXPECT_DOUBLE_EQ(rpp_lookahead_distance(1.0, p), 0.9);         // 1.5 m above the maximum
  p.use_velocity_scaled_lookahead_dist = false;
  EXPECT_DOUBLE_EQ(rpp_lookahead_distance(1.0, p), p.lookahead_dist);
}

TEST(RegulatedPurePursuit, LookaheadPointIsWhereTheCircleCutsThePath) {
  // A path along y = 1 with a point every 0.5 m; robot at the origin, L = 2: the circle cuts the
  // line at x = sqrt(L^2 - 1) = sqrt(3), between the points x = 1.5 and x = 2.0.
  std::vector<Pose2> path;
  for (int i = 0; i <= 10; ++i) path.push_back({0.5 * i, 1.0, 0.0});
  const Pose2 robot{0.0, 0.0, 0.0};
  const RppLookahead a = rpp_lookahead_point(robot, path, 0, 2.0, true);
  EXPECT_NEAR(a.x, std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(a.y, 1.0, 1e-12);
  EXPECT_EQ(a.index, 4);
  // Without interpolation: the first point at least L away, (2.0, 1.0) at sqrt(5) > 2.
  const RppLookahead b = rpp_lookahead_point(robot, path, 0, 2.0, false);
  EXPECT_DOUBLE_EQ(b.x, 2.0);
  // Pruned past the cut: the first point kept is beyond L already, so it is the point.
  EXPECT_DOUBLE_EQ(rpp_lookahead_point(robot, path, 6, 2.0, true).x, 3.0);
  // The whole path within L: its last point.
  const RppLookahead c = rpp_lookahead_point(robot, path, 0, 10.0, true);
  EXPECT_DOUBLE_EQ(c.x, 5.0);
  EXPECT_EQ(c.index, 10);
}

TEST(RegulatedPurePursuit, CurvatureIsTwoYOverTheSquaredDistance) {
  // Robot at (1, 1) facing +y; the point (0, 2) is 1 ahead and 1 to the left: y = 1, d^2 = 2, kappa = 1.
  EXPECT_NEAR(rpp_curvature({1.0, 1.0, M_PI / 2}, 0.0, 2.0), 1.0, 1e-12);
  // The arc through the robot tangent to its heading and through the point: radius 1/kappa. A point
  // on the circle of radius 0.5 centred 0.5 to the robot's right: kappa = -2.
  const double a = 1.0;  // any angle along that circle
  EXPECT_NEAR(rpp_curvature({0.0, 0.0, 0.0}, 0.5 * std::sin(a), -0.5 + 0.5 * std::cos(a)), -2.0, 1e-12);
  EXPECT_EQ(rpp_curvature({0.0, 0.0, 0.0}, 0.02, 0.02), 0.0);  // d^2 = 0.0008 <= 0.001
}

TEST(RegulatedPurePursuit, CurvatureRegulationScalesBySpeedRadiusOverMinRadius) {
  RppParams p;  // R_min 0.9 m, floor 0.25 m/s
  EXPECT_DOUBLE_EQ(rpp_curvature_regulated_speed(0.5, 1.0 / 2.0, p), 0.5);            // R = 2 > R_min
  EXPECT_NEAR(rpp_curvature_regulated_speed(0.5, 1.0 / 0.6, p), 0.5 * 0.6 / 0.9, 1e-12);  // R = 0.6
  EXPECT_DOUBLE_EQ(rpp_curvature_regulated_speed(0.5, -1.0 / 0.3, p), 0.25);          // 0.167: floored
  EXPECT_DOUBLE_EQ(rpp_curvature_regulated_speed(0.2, 1.0 / 0.3, p), 0.2);            // floor above v_des
  p.use_regulated_linear_velocity_scaling = false;
  EXPECT_DOUBLE_EQ(rpp_curvature_regulated_speed(0.5, 1.0 / 0.3, p), 0.5);
}

TEST(RegulatedPurePursuit, ApproachRegulationScalesByDistanceToTheEnd) {
  RppParams p;  // 0.6 m, floor 0.05 m/s
  EXPECT_DOUBLE_EQ(rpp_approach_regulated_speed(0.4, 1.0, 0.3, p), 0.4);              // path left > 0.6
  EXPECT_NEAR(rpp_approach_regulated_speed(0.4, 0.5, 0.3, p), 0.4 * 0.3 / 0.6, 1e-12);
  EXPECT_DOUBLE_EQ(rpp_approach_regulated_speed(0.4, 0.5, 0.03, p), 0.05);            // 0.02: floored
  EXPECT_DOUBLE_EQ(rpp_approach_regulated_speed(0.01, 0.5, 0.03, p), 0.01);           // never above v
}

TEST(RegulatedPurePursuit, RotationToHeadingIsAccelerationAndStopLimited) {
  RppParams p;  // 1.8 rad/s, 3.2 rad/s^2
  const double dt = 0.01;
  EXPECT_NEAR(rpp_rotate_to_heading_omega(1.5, 0.0, dt, p), 3.2 * dt, 1e-12);     // from rest: one period's accel
  EXPECT_NEAR(rpp_rotate_to_heading_omega(-1.5, 0.0, dt, p), -3.2 * dt, 1e-12);
  EXPECT_NEAR(rpp_rotate_to_heading_omega(1.5, 1.8, dt, p), 1.8, 1e-12);          // cruising
  // 0.1 rad to go: w <= sqrt(2 * 3.2 * 0.1) = 0.8 rad/s.
  EXPECT_NEAR(rpp_rotate_to_heading_omega(0.1, 1.8, dt, p), std::sqrt(0.64), 1e-12);
}

TEST(RegulatedPurePursuit, WheelLimitKeepsTheCurvature) {
  ControllerSetup s;  // r = 0.06, b = 0.275
  s.max_wheel_speed_radps = 5.0;  // r w_max = 0.3 m/s
  const double kappa = 2.0;
  const double v = rpp_wheel_limited_speed(1.0, kappa, s);
  EXPECT_NEAR(v * (1.0 + 0.275 * kappa), 0.3, 1e-12);  // the outer wheel exactly at its limit
  EXPECT_DOUBLE_EQ(rpp_wheel_limited_speed(0.1, kappa, s), 0.1);
}

TEST(RegulatedPurePursuit, OnACircleTighterThanMinRadiusTheStepSlowsByTheRadiusRatio) {
  // The robot on a circle of radius 0.45 m (0.1 m/s), level with the reference and at rest: L = 0.3 m
  // (the minimum), the look-ahead point lies on the circle, so kappa = 1 / 0.45 (pure pursuit is exact
  // on a circle; the interpolated point is on a 1 mm chord, up to its sagitta s^2 / 8R = 2.8e-7 m inside,
  // which moves kappa = 2 y / L^2 by up to 2 * 2.8e-7 / 0.09 = 6e-6). With the floor at 0 the speed is
  // v_des R / R_min = 0.1 * 0.45 / 0.9 = 0.05 m/s and omega = kappa v.
  CircleParams cp;
  cp.radius_m = 0.45;
  cp.period_s = 2.0 * M_PI * 0.45 / 0.1;
  const auto circle = make_circle(cp);
  RppParams p;
  p.regulated_linear_scaling_min_speed = 0.0;
  ControllerSetup setup;
  RegulatedPurePursuitController c(p, setup);
  Observation obs;
  obs.reference = circle->sample(0.0);
  obs.pose = obs.reference.pose;
  for (int i = 0; i < c.preview_samples(); ++i) obs.horizon.push_back(circle->sample((i + 1) * setup.period_s));
  const Command cmd = c.step(obs);
  EXPECT_NEAR(c.last_decision().lookahead_m, 0.3, 1e-15);
  EXPECT_NEAR(c.last_decision().curvature, 1.0 / 0.45, 1e-5);
  EXPECT_NEAR(cmd.twist.v, 0.1 * 0.45 / 0.9, 2e-7);  // v ~ R: 0.05 * (6e-6 / 2.22) = 1.4e-7
  EXPECT_NEAR(cmd.twist.omega, cmd.twist.v / 0.45, 1e-6);
  // Nav2's floor (0.25 m/s) is above v_des = 0.1 m/s: the regulation does not act.
  RegulatedPurePursuitController nav2_floor(RppParams{}, setup);
  EXPECT_NEAR(nav2_floor.step(obs).twist.v, 0.1, 1e-12);
}

TEST(RegulatedPurePursuit, TurnsInPlaceTowardsAPointBehindAndThenDrives) {
  // Robot facing -x on a line reference along +x: the look-ahead point is behind (angle pi > 0.785),
  // so the first command turns in place; the loop then tracks the line.
  LineParams lp;
  lp.speed_mps = 0.1;
  const auto line = make_line(lp);
  auto c = testing::make_default_controller("regulated_pure_pursuit");
  Observation obs;
  obs.pose = {0.0, 0.0, M_PI - 0.2};
  obs.reference = line->sample(0.0);
  for (int i = 0; i < c->preview_samples(); ++i) obs.horizon.push_back(line->sample((i + 1) * 0.01));
  const Command cmd = c->step(obs);
  EXPECT_EQ(cmd.twist.v, 0.0);
  EXPECT_LT(cmd.twist.omega, 0.0);  // the shorter way round: the point is at -(pi - 0.2) in the robot frame
  testing::KinematicSimConfig cfg;
  cfg.start = obs.pose;
  cfg.duration_s = 100.0;
  const testing::KinematicRun r = testing::run_kinematic(*c, *line, cfg);
  EXPECT_LT(r.final_error_m, 0.005);
}

TEST(RegulatedPurePursuit, TracksTheFigureEightAndTheLine) {
  // Pure pursuit follows the path's chord of length L: at the figure eight's tightest bend (curvature
  // 4 /m at phi = pi/4 of the lemniscate, a = 1) a chord L = 0.3 m (the minimum look-ahead: v_r
  // lookahead_time <= 0.22 m) lies up to its sagitta L^2 kappa / 8 = 45 mm inside the path; the bound
  // after the first lap is that plus 5 mm for the motors' lag. The curvature regulation does not act
  // here (v_r <= 0.15 m/s is below regulated_linear_scaling_min_speed). The line: as tracking_test.cpp.
  FigureEightParams f;
  f.period_s = 60.0;
  const auto eight = make_figure_eight(f);
  Pose2 start = eight->sample(0.0).pose;
  start.y -= 0.1;
  auto c = testing::make_default_controller("regulated_pure_pursuit");
  testing::KinematicSimConfig cfg;
  cfg.start = start;
  cfg.duration_s = 120.0;
  const testing::KinematicRun r = testing::run_kinematic(*c, *eight, cfg);
  EXPECT_LT(r.max_error_after_half_m, 0.045 + 0.005);
  EXPECT_LT(r.max_error_norm_m, 0.11);
  LineParams lp;
  lp.speed_mps = 0.1;
  const auto line = make_line(lp);
  auto c2 = testing::make_default_controller("regulated_pure_pursuit");
  cfg.start = {0.0, 0.2, 0.0};
  cfg.duration_s = 100.0;
  const testing::KinematicRun l = testing::run_kinematic(*c2, *line, cfg);
  EXPECT_LT(l.final_error_m, 0.005);
  EXPECT_LE(l.max_error_norm_m, 0.2 + 1e-4);
}

}  // namespace
}  // namespace trackbench
