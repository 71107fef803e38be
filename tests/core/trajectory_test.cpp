#include <gtest/gtest.h>

#include <cmath>

#include "core/kinematics.h"
#include "core/trajectory.h"

namespace trackbench {
namespace {

TEST(Trajectory, CircleStartsAtItsPhaseAndMovesCounterClockwise) {
  CircleParams c;
  c.radius_m = 1.0;
  c.period_s = 200.0;
  const auto circle = make_circle(c);
  const ReferenceSample s0 = circle->sample(0.0);
  EXPECT_NEAR(s0.pose.x, 1.0, 1e-15);
  EXPECT_NEAR(s0.pose.y, 0.0, 1e-15);
  EXPECT_NEAR(s0.pose.theta, M_PI / 2.0, 1e-15);
  // v = 2 pi R / T = 0.0314159 m/s; omega = 2 pi / T.
  EXPECT_NEAR(s0.twist.v, 2.0 * M_PI / 200.0, 1e-15);
  EXPECT_NEAR(s0.twist.omega, 2.0 * M_PI / 200.0, 1e-15);
  const ReferenceSample quarter = circle->sample(50.0);
  EXPECT_NEAR(quarter.pose.x, 0.0, 1e-12);
  EXPECT_NEAR(quarter.pose.y, 1.0, 1e-12);
  EXPECT_NEAR(quarter.pose.theta, M_PI, 1e-12);
}

TEST(Trajectory, ClockwiseCircleHasNegativeYawRate) {
  CircleParams c;
  c.direction = -1;
  c.period_s = 10.0;
  const auto circle = make_circle(c);
  EXPECT_LT(circle->sample(1.0).twist.omega, 0.0);
  EXPECT_NEAR(circle->sample(0.0).pose.theta, -M_PI / 2.0, 1e-15);
}

TEST(Trajectory, CircleSamplesAreConsistentWithTheirTwist) {
  // Differentiating the position numerically gives v along the heading.
  CircleParams c;
  c.radius_m = 2.0;
  c.period_s = 30.0;
  c.center_x_m = 1.0;
  c.start_phase_rad = 0.3;
  const auto circle = make_circle(c);
  const double h = 1e-5;
  for (double t : {0.0, 7.0, 21.0}) {
    const auto a = circle->sample(t), b = circle->sample(t + h);
    const double vx = (b.pose.x - a.pose.x) / h, vy = (b.pose.y - a.pose.y) / h;
    EXPECT_NEAR(vx, a.twist.v * std::cos(a.pose.theta), 1e-4);
    EXPECT_NEAR(vy, a.twist.v * std::sin(a.pose.theta), 1e-4);
    EXPECT_NEAR(wrap_angle(b.pose.theta - a.pose.theta) / h, a.twist.omega, 1e-6);
  }
}

TEST(Trajectory, RegistryCreatesALineFromDefaults) {
  const TrajectoryEntry* entry = find_trajectory("line");
  ASSERT_NE(entry, nullptr);
  ParamSet p = defaults_of(entry->params);
  p.set("speed_mps", 0.5);
  p.set("heading_rad", M_PI / 2.0);
  const auto line = entry->create(p);
  const auto s = line->sample(2.0);
  EXPECT_NEAR(s.pose.x, 0.0, 1e-15);
  EXPECT_NEAR(s.pose.y, 1.0, 1e-15);
  EXPECT_EQ(find_trajectory("spiral"), nullptr);
}

}  // namespace
}  // namespace trackbench
