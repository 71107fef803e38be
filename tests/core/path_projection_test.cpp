// The path geometry behind the cross- and along-track metrics: closest_time and arc_length.
#include <gtest/gtest.h>

#include <cmath>

#include "core/kinematics.h"
#include "core/trajectory.h"

namespace trackbench {
namespace {

// Arc length by the sum of chords over n pieces: an independent check of arc_length (the chord
// sum underestimates by about L h^2 kappa^2 / 24, below 1e-10 m at these sizes).
double chord_sum(const Trajectory& path, double t0, double t1, int n = 200000) {
  double sum = 0.0;
  Pose2 prev = path.sample(t0).pose;
  for (int i = 1; i <= n; ++i) {
    const Pose2 p = path.sample(t0 + (t1 - t0) * i / n).pose;
    sum += std::hypot(p.x - prev.x, p.y - prev.y);
    prev = p;
  }
  return t1 >= t0 ? sum : -sum;
}

// The chord sum's error falls as 1/n^2 on a smooth path; Richardson's step (4 S(2n) - S(n)) / 3
// removes that term, leaving one of order 1/n^4: at n = 20000 on a 200 s lap, far below the
// 1e-7 m the test asks, from 60000 samples (the plain sum needed 2000000).
double chord_sum_extrapolated(const Trajectory& path, double t0, double t1, int n) {
  return (4.0 * chord_sum(path, t0, t1, 2 * n) - chord_sum(path, t0, t1, n)) / 3.0;
}

// A point `offset` to the left of the path at time t (along the normal).
std::pair<double, double> left_of(const Trajectory& path, double t, double offset) {
  const ReferenceSample s = path.sample(t);
  return {s.pose.x - offset * std::sin(s.pose.theta), s.pose.y + offset * std::cos(s.pose.theta)};
}

double distance_to(const Trajectory& path, double tau, double x, double y) {
  const Pose2 c = path.sample(tau).pose;
  return std::hypot(x - c.x, y - c.y);
}

TEST(PathProjection, APointOnARadiusOfOnePointOneIsATenthFromTheUnitCircle) {
  // Unit circle, one lap per 200 s: the point at polar angle 0.3 rad and radius 1.1 projects
  // to the path point at angle 0.3, passed at tau = 0.3 / (2 pi / 200) = 9.5493 s, 0.1 m away.
  const auto circle = make_circle(CircleParams{});
  const double x = 1.1 * std::cos(0.3), y = 1.1 * std::sin(0.3);
  const double tau = circle->closest_time(x, y, 0.0);
  EXPECT_NEAR(tau, 0.3 / (2.0 * M_PI / 200.0), 1e-12);
  EXPECT_NEAR(distance_to(*circle, tau, x, y), 0.1, 1e-15);
}

TEST(PathProjection, ARobotOnTheCircleLaggingByAnAngleLagsByRadiusTimesTheAngle) {
  // Radius 1.5, period 100 s: at t = 40 s the reference is at 2 pi 40 / 100 = 2.5133 rad; a
  // robot on the circle 0.2 rad behind is 0 from the path and 1.5 * 0.2 = 0.3 m behind along it.
  CircleParams c;
  c.radius_m = 1.5;
  c.period_s = 100.0;
  const auto circle = make_circle(c);
  const double phi = 2.0 * M_PI * 40.0 / 100.0 - 0.2;
  const double x = 1.5 * std::cos(phi), y = 1.5 * std::sin(phi);
  const double tau = circle->closest_time(x, y, 39.0);
  EXPECT_NEAR(distance_to(*circle, tau, x, y), 0.0, 1e-14);
  EXPECT_NEAR(circle->arc_length(tau, 40.0), 0.3, 1e-13);
}

TEST(PathProjection, ClockwiseCircleLagIsAlsoPositive) {
  // Clockwise: the robot 0.1 rad "behind" is at a larger polar angle; the lag is R * 0.1.
  CircleParams c;
  c.direction = -1;
  const auto circle = make_circle(c);
  const double phi = -2.0 * M_PI * 10.0 / 200.0 + 0.1;
  const double tau = circle->closest_time(std::cos(phi), std::sin(phi), 10.0);
  EXPECT_NEAR(circle->arc_length(tau, 10.0), 0.1, 1e-13);
}

TEST(PathProjection, LineProjectionIsTheFootOfThePerpendicular) {
  // Line along x at 0.2 m/s: (1.0, 0.3) has its foot at x = 1.0, passed at tau = 1.0 / 0.2 = 5 s,
  // 0.3 m away; the reference at t = 10 s is at x = 2.0, so the robot lags 1.0 m.
  LineParams l;
  l.speed_mps = 0.2;
  const auto line = make_line(l);
  const double tau = line->closest_time(1.0, 0.3, 9.0);
  EXPECT_NEAR(tau, 5.0, 1e-14);
  EXPECT_NEAR(distance_to(*line, tau, 1.0, 0.3), 0.3, 1e-15);
  EXPECT_NEAR(line->arc_length(tau, 10.0), 1.0, 1e-14);
}

TEST(PathProjection, FigureEightKeepsItsBranchAtTheCrossing) {
  // Gerono eight, a = 1: at phi = 0 the path crosses the centre heading 45 degrees, with zero
  // curvature (x'' = y'' = 0), and the other branch crosses it heading 135 degrees, i.e. along
  // the first branch's normal. A point 0.05 m along that normal is about 0 from the other branch
  // but, searched from the first branch (hint 0), projects to its foot there: tau = 0, 0.05 m.
  const auto eight = make_figure_eight(FigureEightParams{});
  const auto [x, y] = left_of(*eight, 0.0, 0.05);
  const double tau = eight->closest_time(x, y, 0.0);
  EXPECT_NEAR(tau, 0.0, 1e-6);
  EXPECT_NEAR(distance_to(*eight, tau, x, y), 0.05, 1e-12);
}

TEST(PathProjection, FigureEightOffsetPointProjectsToItsFootAndLagIsTheArc) {
  // A point 0.04 m off the lobe at t = 30 s (radius of curvature there > 0.3 m) projects back to
  // t = 30 s; the reference at t = 33 s is ahead by the arc from 30 to 33 s (chord sum).
  const auto eight = make_figure_eight(FigureEightParams{});
  const auto [x, y] = left_of(*eight, 30.0, -0.04);
  const double tau = eight->closest_time(x, y, 31.5);
  EXPECT_NEAR(tau, 30.0, 1e-7);
  EXPECT_NEAR(distance_to(*eight, tau, x, y), 0.04, 1e-12);
  EXPECT_NEAR(eight->arc_length(tau, 33.0), chord_sum(*eight, 30.0, 33.0), 1e-9);
}

TEST(PathProjection, WaypointSplineOffsetPointProjectsToItsFoot) {
  // The default five waypoints, 0.05 m outside the path at t = 70 s; lag to t = 72.5 s by the
  // chord sum, and an arc of a whole lap equals the chord sum of the lap.
  WaypointsParams w;
  w.points_m = {{1.0, 0.0}, {0.4, 0.8}, {-0.6, 0.6}, {-1.0, -0.3}, {0.1, -0.8}};
  const auto spline = make_waypoints(w);
  const auto [x, y] = left_of(*spline, 70.0, -0.05);
  const double tau = spline->closest_time(x, y, 69.0);
  EXPECT_NEAR(tau, 70.0, 1e-7);
  EXPECT_NEAR(distance_to(*spline, tau, x, y), 0.05, 1e-12);
  EXPECT_NEAR(spline->arc_length(tau, 72.5), chord_sum(*spline, 70.0, 72.5), 1e-9);
  EXPECT_NEAR(spline->arc_length(0.0, 200.0), chord_sum_extrapolated(*spline, 0.0, 200.0, 20000), 1e-7);
}

TEST(PathProjection, LocalSearchFollowsARobotFarFromItsHint) {
  // The hint 40 s (a fifth of a lap) away from the true foot: the window (+-25 s) moves along
  // until the minimum is inside it.
  const auto eight = make_figure_eight(FigureEightParams{});
  const auto [x, y] = left_of(*eight, 70.0, 0.02);
  const double tau = eight->closest_time(x, y, 30.0);
  EXPECT_NEAR(tau, 70.0, 1e-7);
}

}  // namespace
}  // namespace trackbench
