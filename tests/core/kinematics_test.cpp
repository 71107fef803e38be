#include <gtest/gtest.h>

#include <cmath>

#include "core/kinematics.h"

namespace trackbench {
namespace {

const DiffDriveGeometry kPaperRobot{0.06, 0.275};

TEST(Kinematics, ForwardKinematicsMatchesPaperEquations14And15) {
  // wr = 6, wl = 4 rad/s: v = 0.06 (6 + 4) / 2 = 0.3 m/s; omega = 0.06 (6 - 4) / 0.55 = 0.218181.. rad/s.
  const Twist2 t = forward_kinematics(kPaperRobot, {4.0, 6.0});
  EXPECT_NEAR(t.v, 0.3, 1e-15);
  EXPECT_NEAR(t.omega, 0.12 / 0.55, 1e-15);
}

TEST(Kinematics, InverseKinematicsMatchesPaperEquations16And17) {
  // v = 0.3 m/s, omega = 1 rad/s: wr = (0.3 + 0.275) / 0.06 = 9.5833.., wl = (0.3 - 0.275) / 0.06 = 0.41666..
  const WheelSpeeds w = inverse_kinematics(kPaperRobot, {0.3, 1.0});
  EXPECT_NEAR(w.right, 0.575 / 0.06, 1e-13);
  EXPECT_NEAR(w.left, 0.025 / 0.06, 1e-13);
}

TEST(Kinematics, InverseThenForwardIsIdentity) {
  for (double v : {-0.5, 0.0, 0.031, 1.2}) {
    for (double omega : {-2.0, 0.0, 0.0314, 3.0}) {
      const Twist2 back = forward_kinematics(kPaperRobot, inverse_kinematics(kPaperRobot, {v, omega}));
      EXPECT_NEAR(back.v, v, 1e-14);
      EXPECT_NEAR(back.omega, omega, 1e-14);
    }
  }
}

TEST(Kinematics, SpinInPlaceHasZeroForwardSpeed) {
  // +-5 rad/s: omega = 0.06 * 10 / 0.55 = 1.0909.. rad/s, the figure the physics spin test expects.
  const Twist2 t = forward_kinematics(kPaperRobot, {-5.0, 5.0});
  EXPECT_NEAR(t.v, 0.0, 1e-15);
  EXPECT_NEAR(t.omega, 0.6 / 0.55, 1e-15);
}

TEST(Kinematics, WrapAngleMapsIntoHalfOpenIntervalMinusPiPi) {
  EXPECT_DOUBLE_EQ(wrap_angle(M_PI), M_PI);
  EXPECT_DOUBLE_EQ(wrap_angle(-M_PI), M_PI);
  EXPECT_NEAR(wrap_angle(3.0 * M_PI / 2.0), -M_PI / 2.0, 1e-15);
  EXPECT_NEAR(wrap_angle(-7.0), -7.0 + 2.0 * M_PI, 1e-15);
  EXPECT_NEAR(wrap_angle(100.0), 100.0 - 32.0 * M_PI, 1e-12);
}

TEST(Kinematics, IntegratingAnArcStaysOnTheCircle) {
  // v = 0.5, omega = 0.5: radius 1 m, centre at (0, 1) for a start at the origin heading +x.
  Pose2 p;
  for (int i = 0; i < 1000; ++i) {
    p = integrate_unicycle(p, {0.5, 0.5}, 0.01);
    EXPECT_NEAR(std::hypot(p.x, p.y - 1.0), 1.0, 1e-12);
  }
  // 10 s at 0.5 rad/s: theta = 5 rad, wrapped.
  EXPECT_NEAR(p.theta, wrap_angle(5.0), 1e-12);
}

TEST(Kinematics, TrackingErrorIsReferenceMinusActual) {
  const TrackingError e = tracking_error({1.0, 2.0, 3.0}, {0.7, 2.4, -3.0});
  EXPECT_NEAR(e.ex, 0.3, 1e-15);
  EXPECT_NEAR(e.ey, -0.4, 1e-15);
  EXPECT_NEAR(e.norm, 0.5, 1e-15);
  EXPECT_NEAR(e.heading, 6.0 - 2.0 * M_PI, 1e-15);
}

}  // namespace
}  // namespace trackbench
