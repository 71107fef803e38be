// The trajectories added with the controllers (figure_eight, waypoints): analytic heading, speed
// and yaw rate against finite differences of the position.
#include <gtest/gtest.h>

#include <cmath>

#include "core/kinematics.h"
#include "core/trajectory.h"

namespace trackbench {
namespace {

// Central differences with h = 1 ms: truncation error ~ h^2 |x'''| / 6, well below 1e-6 for these
// slow paths; tolerance 1e-6 on v and omega.
void expect_consistent_derivatives(const Trajectory& traj, double t_end) {
  const double h = 1e-3;
  for (double t = 0.37; t < t_end; t += t_end / 97.0) {
    const ReferenceSample a = traj.sample(t - h), s = traj.sample(t), b = traj.sample(t + h);
    const double vx = (b.pose.x - a.pose.x) / (2 * h), vy = (b.pose.y - a.pose.y) / (2 * h);
    EXPECT_NEAR(s.twist.v, std::hypot(vx, vy), 1e-6) << t;
    EXPECT_NEAR(wrap_angle(s.pose.theta - std::atan2(vy, vx)), 0.0, 1e-6) << t;
    EXPECT_NEAR(s.twist.omega, wrap_angle(b.pose.theta - a.pose.theta) / (2 * h), 1e-6) << t;
  }
}

TEST(FigureEight, HeadingSpeedAndYawRateMatchTheDerivativesOfItsPosition) {
  FigureEightParams p;
  p.half_width_m = 1.5;
  p.rotation_rad = 0.4;
  p.center_x_m = 0.3;
  p.period_s = 40.0;
  expect_consistent_derivatives(*make_figure_eight(p), 40.0);
}

TEST(FigureEight, StartsAtTheCrossingPointAlongItsAxis) {
  // phi = 0: (a sin 0, a/2 sin 0) = centre; velocity a w (cos 0, cos 0) = a w (1, 1): heading pi/4
  // in the eight's frame, speed a w sqrt(2).
  FigureEightParams p;
  p.center_x_m = 2.0;
  p.center_y_m = -1.0;
  const ReferenceSample s = make_figure_eight(p)->sample(0.0);
  EXPECT_NEAR(s.pose.x, 2.0, 1e-12);
  EXPECT_NEAR(s.pose.y, -1.0, 1e-12);
  EXPECT_NEAR(s.pose.theta, M_PI / 4.0, 1e-12);
  EXPECT_NEAR(s.twist.v, 2.0 * M_PI / 200.0 * std::sqrt(2.0), 1e-12);
}

WaypointsParams square_ish() {
  WaypointsParams w;
  w.points_m = {{1.0, 0.0}, {0.4, 0.8}, {-0.6, 0.6}, {-1.0, -0.3}, {0.1, -0.8}};
  w.period_s = 100.0;
  return w;
}

TEST(Waypoints, PathPassesThroughTheFirstWaypointAndClosesSmoothly) {
  const auto traj = make_waypoints(square_ish());
  const ReferenceSample start = traj->sample(0.0), lap = traj->sample(100.0);
  EXPECT_NEAR(start.pose.x, 1.0, 1e-12);
  EXPECT_NEAR(start.pose.y, 0.0, 1e-12);
  // One lap later: same point, same heading, same speed and yaw rate (periodic spline, C2).
  EXPECT_NEAR(lap.pose.x, start.pose.x, 1e-9);
  EXPECT_NEAR(lap.pose.y, start.pose.y, 1e-9);
  EXPECT_NEAR(wrap_angle(lap.pose.theta - start.pose.theta), 0.0, 1e-9);
  EXPECT_NEAR(lap.twist.omega, start.twist.omega, 1e-9);
  EXPECT_NEAR(traj->size_m(), 1.0, 1e-12);  // bounding box 2 x 1.6: half the larger side
}

TEST(Waypoints, HeadingSpeedAndYawRateMatchTheDerivativesOfItsPosition) {
  expect_consistent_derivatives(*make_waypoints(square_ish()), 100.0);
}

TEST(Waypoints, RejectsTwoCoincidentConsecutiveWaypoints) {
  const TrajectoryEntry* entry = find_trajectory("waypoints");
  ASSERT_NE(entry, nullptr);
  ParamSet p = defaults_of(entry->params);
  p.set("points", NumberMatrix{{0.0, 0.0}, {1.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}});
  EXPECT_EQ(entry->check(p), "points: waypoints 1 and 2 coincide (the path closes from the last to the first)");
  WaypointsParams w;
  w.points_m = {{0.0, 0.0}, {1.0, 0.0}};
  EXPECT_THROW(make_waypoints(w), std::invalid_argument);
}

TEST(TrajectoryRegistry, CreatesTheNewTrajectoriesWithTheirDefaults) {
  for (const char* name : {"figure_eight", "waypoints"}) {
    const TrajectoryEntry* entry = find_trajectory(name);
    ASSERT_NE(entry, nullptr) << name;
    EXPECT_GT(entry->create(defaults_of(entry->params))->size_m(), 0.0) << name;
  }
}

}  // namespace
}  // namespace trackbench
