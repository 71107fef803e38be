#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/route.h"

namespace trackbench {
namespace {

// The L of scenarios/routes/l_shape.csv: (0,0) -> (2,0) -> (2,2), the corner rounded with 0.5 m.
std::vector<PathPiece> l_shape() {
  CornerPath c;
  c.points_m = {{0.0, 0.0}, {2.0, 0.0}, {2.0, 2.0}};
  c.radius_m = {0.0, 0.5, 0.0};
  return pieces_from_corners(c);
}

RouteParams l_route() {
  RouteParams p;
  p.pieces = l_shape();
  p.limits = {0.3, 0.5, 0.5, 0.1};
  return p;
}

// The profile the L must have, written out phase by phase by hand: rise to the cruise, cruise,
// slow to sqrt(0.1 * 0.5) for the arc, hold it round the arc, rise again, cruise, stop.
struct HandPhase {
  double duration_s, v0, accel;
};
std::vector<HandPhase> l_profile_by_hand() {
  const double c = 0.3, a = 0.5, v_arc = std::sqrt(0.1 * 0.5), arc = 0.5 * M_PI / 2.0;
  const double rise = c * c / (2 * a), to_arc = (c * c - v_arc * v_arc) / (2 * a);
  return {{c / a, 0.0, a},
          {(1.5 - rise - to_arc) / c, c, 0.0},
          {(c - v_arc) / a, c, -a},
          {arc / v_arc, v_arc, 0.0},
          {(c - v_arc) / a, v_arc, a},
          {(1.5 - to_arc - rise) / c, c, 0.0},
          {c / a, c, -a}};
}

double speed_by_hand(double t) {
  for (const HandPhase& ph : l_profile_by_hand()) {
    if (t < ph.duration_s) return ph.v0 + ph.accel * t;
    t -= ph.duration_s;
  }
  return 0.0;
}

TEST(Route, CornersMakeStraightLinesJoinedByTangentArcs) {
  const std::vector<PathPiece> p = l_shape();
  ASSERT_EQ(p.size(), 3u);
  EXPECT_NEAR(p[0].length_m, 1.5, 1e-12);
  EXPECT_EQ(p[0].curvature_1pm, 0.0);
  EXPECT_NEAR(p[1].length_m, 0.25 * M_PI, 1e-12);
  EXPECT_NEAR(p[1].curvature_1pm, 2.0, 1e-12);
  EXPECT_NEAR(p[2].x_m, 2.0, 1e-12);
  EXPECT_NEAR(p[2].y_m, 0.5, 1e-12);
  EXPECT_NEAR(p[2].heading_rad, M_PI / 2.0, 1e-12);
  EXPECT_NEAR(p[2].length_m, 1.5, 1e-12);
}

TEST(Route, TheReferenceSpeedIsTheTrapezoidalProfileWithTheLateralLimit) {
  const auto route = make_route(l_route());
  double end = 0.0;
  for (const HandPhase& ph : l_profile_by_hand()) end += ph.duration_s;
  EXPECT_NEAR(route->end_time_s(), end, 1e-9);
  EXPECT_NEAR(end, 14.1513135, 1e-6);
  for (int i = 0; i <= 4000; ++i) {
    const double t = end * i / 4000.0;
    const double v = route->sample(t).twist.v, expected = speed_by_hand(t);
    EXPECT_LE(std::abs(v - expected), 1e-6 * std::max(expected, 1e-6)) << "t = " << t;
  }
}

TEST(Route, ThePoseMovesAtTheReferenceSpeedAlongItsHeading) {
  const auto route = make_route(l_route());
  const double h = 1e-5;
  for (int i = 1; i < 1000; ++i) {
    const double t = route->end_time_s() * i / 1000.0;
    const ReferenceSample s = route->sample(t), a = route->sample(t - h), b = route->sample(t + h);
    const double moved = std::hypot(b.pose.x - a.pose.x, b.pose.y - a.pose.y) / (2 * h);
    if (s.twist.v < 0.01) continue;  // the start and the stop: the central difference straddles a kink in v
    EXPECT_NEAR(moved / s.twist.v, 1.0, 1e-6) << "t = " << t;
    EXPECT_NEAR(std::atan2(b.pose.y - a.pose.y, b.pose.x - a.pose.x), s.pose.theta, 1e-6) << "t = " << t;
    // omega = v * curvature: 2 rad/m on the arc, 0 on the straights, and the lateral limit holds.
    EXPECT_LE(s.twist.v * std::abs(s.twist.omega), 0.1 + 1e-12) << "t = " << t;
  }
}

TEST(Route, TheStraightsStayStraightAndTheReferenceStopsAtTheEnd) {
  const auto route = make_route(l_route());
  for (int i = 0; i <= 500; ++i) {
    const ReferenceSample s = route->sample(route->end_time_s() * i / 500.0);
    if (s.pose.x < 1.5) {
      EXPECT_EQ(s.pose.y, 0.0);
    }
    if (s.pose.y > 0.5) {
      EXPECT_NEAR(s.pose.x, 2.0, 1e-15);
    }
  }
  for (const double after : {0.0, 1.0, 100.0}) {
    const ReferenceSample s = route->sample(route->end_time_s() + after);
    EXPECT_NEAR(s.pose.x, 2.0, 1e-12);
    EXPECT_NEAR(s.pose.y, 2.0, 1e-12);
    EXPECT_EQ(s.twist.v, 0.0);
    EXPECT_EQ(s.twist.omega, 0.0);
  }
  const ReferenceSample before = route->sample(-1.0);
  EXPECT_EQ(before.pose.x, 0.0);
  EXPECT_EQ(before.twist.v, 0.0);
}

TEST(Route, ClosestTimeIsTheFootOfThePerpendicularAndArcLengthIsExact) {
  const auto route = make_route(l_route());
  // 0.1 m left of the first straight at x = 1: the foot is (1, 0); on the arc, the point 0.1 m
  // outside it at 45 degrees has its foot on the arc.
  const double t1 = route->closest_time(1.0, 0.1, 3.0);
  EXPECT_NEAR(route->sample(t1).pose.x, 1.0, 1e-9);
  EXPECT_NEAR(route->sample(t1).pose.y, 0.0, 1e-12);
  const double c = std::cos(-M_PI / 4.0), s = std::sin(-M_PI / 4.0);
  const double t2 = route->closest_time(1.5 + 0.6 * c, 0.5 + 0.6 * s, t1);
  EXPECT_NEAR(route->sample(t2).pose.x, 1.5 + 0.5 * c, 1e-9);
  EXPECT_NEAR(route->sample(t2).pose.y, 0.5 + 0.5 * s, 1e-9);
  // Beyond the end: the end.
  EXPECT_NEAR(route->closest_time(2.0, 3.0, 10.0), route->end_time_s(), 1e-12);
  EXPECT_NEAR(route->arc_length(0.0, route->end_time_s()), 3.0 + 0.25 * M_PI, 1e-12);
  EXPECT_NEAR(route->arc_length(0.0, 0.6), 0.09, 1e-12);
}

TEST(Route, ClosedRouteDrivesItsLapsAndTheProjectionStaysOnItsLap) {
  CornerPath square;
  square.points_m = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  square.radius_m = {0.4, 0.4, 0.4, 0.4};
  square.closed = true;
  RouteParams one;
  one.pieces = pieces_from_corners(square);
  ASSERT_EQ(one.pieces.size(), 8u);
  // Starts where the first corner's arc ends, on the first edge, heading east.
  EXPECT_NEAR(one.pieces[0].x_m, 0.4, 1e-12);
  EXPECT_NEAR(one.pieces[0].y_m, 0.0, 1e-12);
  RouteParams three = one;
  three.laps = 3;
  const auto r1 = make_route(one), r3 = make_route(three);
  const double lap = 4 * 1.2 + 2 * M_PI * 0.4;
  EXPECT_NEAR(r3->arc_length(0.0, r3->end_time_s()), 3 * lap, 1e-9);
  EXPECT_GT(r3->end_time_s(), 2.5 * r1->end_time_s());
  // Halfway through the second lap the robot's closest point is on the second lap.
  const double t_mid = 0.5 * r3->end_time_s();
  const ReferenceSample at = r3->sample(t_mid);
  const double tau = r3->closest_time(at.pose.x, at.pose.y + 1e-3, t_mid - 0.5);
  EXPECT_NEAR(tau, t_mid, 0.05);
  // The closed route ends where it started.
  const ReferenceSample end = r3->sample(r3->end_time_s());
  EXPECT_NEAR(end.pose.x, 0.4, 1e-9);
  EXPECT_NEAR(end.pose.y, 0.0, 1e-9);
}

TEST(Route, SegmentsGiveTheSameLAsCorners) {
  const auto pieces = pieces_from_segments(Pose2{0, 0, 0}, {{1.5, 0.0}, {0.25 * M_PI, M_PI / 2}, {1.5, 0.0}});
  RouteParams p = l_route();
  p.pieces = pieces;
  const auto route = make_route(p);
  const ReferenceSample end = route->sample(route->end_time_s());
  EXPECT_NEAR(end.pose.x, 2.0, 1e-12);
  EXPECT_NEAR(end.pose.y, 2.0, 1e-12);
  EXPECT_NEAR(route->end_time_s(), make_route(l_route())->end_time_s(), 1e-9);
}

TEST(Route, ImpossibleCornersAreRefusedNamingTheWaypoint) {
  const auto message = [](CornerPath c) {
    try {
      pieces_from_corners(c);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CornerPath big;
  big.points_m = {{0, 0}, {1, 0}, {1, 1}, {2, 1}};
  big.radius_m = {0, 0.8, 0.8, 0};
  EXPECT_EQ(message(big),
            "waypoints 1 and 2: their corner arcs need 1.6 m of the 1 m edge between them; make the radii smaller");
  CornerPath back;
  back.points_m = {{0, 0}, {1, 0}, {0, 0}};
  back.radius_m = {0, 0.1, 0};
  EXPECT_EQ(message(back), "waypoint 1: the path turns back on itself");
  CornerPath sharp;
  sharp.points_m = {{0, 0}, {1, 0}, {1, 1}};
  sharp.radius_m = {0, 0, 0};
  EXPECT_EQ(message(sharp),
            "waypoint 1: the corner turns by 1.5708 rad and needs a radius > 0 (a wheeled robot cannot turn on a "
            "point at speed)");
  CornerPath one;
  one.points_m = {{0, 0}};
  one.radius_m = {0};
  EXPECT_EQ(message(one), "expected at least 2 waypoints for an open path, got 1");
  // Collinear waypoints need no radius: the path goes straight on.
  CornerPath straight;
  straight.points_m = {{0, 0}, {1, 0}, {3, 0}};
  straight.radius_m = {0, 0, 0};
  const auto pieces = pieces_from_corners(straight);
  ASSERT_EQ(pieces.size(), 2u);
  EXPECT_EQ(pieces[1].curvature_1pm, 0.0);
}

}  // namespace
}  // namespace trackbench
