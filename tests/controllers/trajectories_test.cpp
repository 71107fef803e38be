// The trajectories added with the controllers (figure_eight, waypoints): analytic heading, speed
// and yaw rate against finite differences of the position.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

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

// A rounded square (side 2 m, corners of radius 0.3 m given by three points each) with a
// waypoint in the middle of each edge: every edge has three collinear waypoints. The C2 spline
// alone bowed those edges off the line by 18.4 mm; now each edge is the straight line itself.
WaypointsParams rounded_square() {
  WaypointsParams w;
  const double r = 0.3, c = 1.0 - r, d = r * (1.0 - std::sqrt(0.5));
  for (int k = 0; k < 4; ++k) {
    // Corner k (at angle 45 + 90 k degrees), then the middle of the next edge; rotated by 90 k.
    const std::vector<std::pair<double, double>> local = {{1.0, c}, {1.0 - d, 1.0 - d}, {c, 1.0}, {0.0, 1.0}};
    for (const auto& [x, y] : local) {
      const double a = k * M_PI / 2.0;
      w.points_m.emplace_back(std::cos(a) * x - std::sin(a) * y, std::sin(a) * x + std::cos(a) * y);
    }
  }
  w.period_s = 50.0;
  return w;
}

TEST(Waypoints, CollinearWaypointsGiveAStraightEdge) {
  const auto traj = make_waypoints(rounded_square());
  // The edge x = 1 runs from (1, -0.7) to (1, 0.7); sample the whole lap and measure how far the
  // points with |y| < 0.7 that are near x = 1 stray from it.
  double worst = 0.0;
  int on_edge = 0;
  for (double t = 0.0; t < 50.0; t += 0.01) {
    const ReferenceSample s = traj->sample(t);
    if (s.pose.x > 0.9 && std::abs(s.pose.y) < 0.7 - 1e-9) {
      worst = std::max(worst, std::abs(s.pose.x - 1.0));
      EXPECT_NEAR(s.twist.omega, 0.0, 1e-9) << t;  // no curvature on a straight edge
      ++on_edge;
    }
  }
  EXPECT_GT(on_edge, 300);  // 1.4 m of the 7.6 m lap at 0.15 m/s: about 9 s, 900 samples
  EXPECT_LT(worst, 1e-12);
}

TEST(Waypoints, TheReferenceSpeedIsTheLengthOverThePeriodEverywhere) {
  // Along the curves the chord parameter's rate differs from the speed by a few per cent; the
  // arc-length parametrisation makes it the same everywhere.
  for (const WaypointsParams& w : {rounded_square(), square_ish()}) {
    const auto traj = make_waypoints(w);
    const double v0 = traj->sample(0.0).twist.v;
    double lowest = v0, highest = v0;
    const double h = 1e-4;
    for (double t = 0.05; t < w.period_s; t += w.period_s / 1000.0) {
      const ReferenceSample s = traj->sample(t);
      lowest = std::min(lowest, s.twist.v);
      highest = std::max(highest, s.twist.v);
      // The pose moves at that speed (central difference of the position).
      const ReferenceSample a = traj->sample(t - h), b = traj->sample(t + h);
      EXPECT_NEAR(std::hypot(b.pose.x - a.pose.x, b.pose.y - a.pose.y) / (2 * h), s.twist.v, 1e-6 * s.twist.v) << t;
    }
    EXPECT_LT((highest - lowest) / v0, 1e-6);
  }
  // The speed times the period is the path's length: measured here independently of the
  // quadrature, as the sum of 100 000 chords of the lap (their error ~ L (kappa ds)^2 / 24, < 1e-9 m).
  const auto traj = make_waypoints(rounded_square());
  double polyline = 0.0;
  ReferenceSample last = traj->sample(0.0);
  for (int k = 1; k <= 100000; ++k) {
    const ReferenceSample s = traj->sample(50.0 * k / 100000.0);
    polyline += std::hypot(s.pose.x - last.pose.x, s.pose.y - last.pose.y);
    last = s;
  }
  EXPECT_NEAR(traj->sample(1.0).twist.v * 50.0, polyline, 1e-6 * polyline);
  // And it is nearly the rounded square's: the spline's corners run 1.1 mm inside the circles.
  EXPECT_NEAR(polyline, 4 * 1.4 + 2 * M_PI * 0.3, 0.01);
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
