// Physics against kinematics, open loop, on the real Bullet world (the paper's robot from
// models/diffbot.urdf, the paper's motor model, the default physics settings).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "core/kinematics.h"
#include "sim/scenario.h"
#include "sim/simulation.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

using trackbench::testing::kScenarios;

std::vector<TickRecord> run_all(const Scenario& sc, Pose2* end = nullptr) {
  Simulation sim(sc);
  std::vector<TickRecord> out;
  while (!sim.done()) out.push_back(sim.tick());
  if (end) *end = sim.bullet()->world().pose();
  return out;
}

TEST(PhysicsKinematics, StraightRunCoversRTimesOmegaTimesTWithinOnePercent) {
  // Both wheels at 5 rad/s for 10 s: r w t = 0.06 * 5 * 10 = 3.0 m along x, no lateral motion.
  const Scenario sc = load_scenario(kScenarios + "open_loop_straight.yaml");
  Pose2 end;
  run_all(sc, &end);
  EXPECT_NEAR(end.x, 3.0, 0.01 * 3.0);
  EXPECT_LT(std::abs(end.y), 0.01);
  EXPECT_LT(std::abs(end.theta), 0.01);
}

TEST(PhysicsKinematics, SpinInPlaceTurnsAtTheKinematicYawRateAndStaysPut) {
  // -5 / +5 rad/s: omega = r (wr - wl) / (2 b) = 0.06 * 10 / 0.55 = 1.0909 rad/s. The yaw rate is
  // measured over t in [2, 10] s, after the motor transient (it settles in about 0.9 s).
  const Scenario sc = load_scenario(kScenarios + "open_loop_spin.yaml");
  Pose2 end;
  const auto recs = run_all(sc, &end);
  const double expected = 0.06 * 10.0 / (2.0 * 0.275);
  double turned = 0.0;
  double max_drift = 0.0;
  for (size_t i = 1; i < recs.size(); ++i) {
    if (recs[i].t > 2.0) turned += wrap_angle(recs[i].pose.theta - recs[i - 1].pose.theta);
    max_drift = std::max(max_drift, std::hypot(recs[i].pose.x, recs[i].pose.y));
  }
  const double span = recs.back().t - 2.0;
  EXPECT_NEAR(turned / span, expected, 0.02 * expected);
  EXPECT_LT(max_drift, 0.01);
}

TEST(PhysicsKinematics, ConstantArcHasTheRadiusVOverOmega) {
  // v = 0.3 m/s, omega = 0.5 rad/s: radius v / omega = 0.6 m. The circle is fitted (algebraic
  // least squares, Kasa) to the path after 3 s, once the ramp and the motor transient are over.
  const Scenario sc = load_scenario(kScenarios + "open_loop_straight.yaml",
                                    {{"controller.mode", "twist"},
                                     {"controller.schedule", "[[0, 0.3, 0.5]]"},
                                     {"controller.ramp_s", "0.5"},
                                     {"duration_s", "20"}});
  const auto recs = run_all(sc);
  std::vector<Eigen::Vector2d> pts;
  for (const auto& r : recs)
    if (r.t > 3.0) pts.emplace_back(r.pose.x, r.pose.y);
  Eigen::MatrixXd A(pts.size(), 3);
  Eigen::VectorXd b(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    A.row(i) << 2 * pts[i].x(), 2 * pts[i].y(), 1.0;
    b(i) = pts[i].squaredNorm();
  }
  const Eigen::Vector3d c = A.colPivHouseholderQr().solve(b);
  const double radius = std::sqrt(c(2) + c(0) * c(0) + c(1) * c(1));
  EXPECT_NEAR(radius, 0.6, 0.02 * 0.6);
}

TEST(PhysicsKinematics, EveryPhysicsStepIsExactlyOneBulletStep) {
  // Lockstep: stepSimulation(dt, 0) must neither interpolate nor catch up.
  const Scenario sc = load_scenario(kScenarios + "open_loop_straight.yaml");
  World world(sc.robot, sc.wheels, sc.physics, sc.initial_pose);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(world.step(), 1);
  EXPECT_NEAR(world.time_s(), 100 * sc.physics.dt_s, 1e-12);
}

TEST(PhysicsKinematics, RobotStandsOnItsWheelsAtTheRightHeight) {
  // At rest for 1 s the axle stays one wheel radius above the ground, level.
  const Scenario sc = load_scenario(kScenarios + "open_loop_straight.yaml");
  World world(sc.robot, sc.wheels, sc.physics, Pose2{0.5, -0.2, 0.3});
  for (int i = 0; i < 1000; ++i) world.step();
  const Eigen::Isometry3d root = world.root_transform();
  EXPECT_NEAR(root.translation().z(), 0.06, 1e-3);
  EXPECT_GT(root.linear()(2, 2), std::cos(0.01));  // tilted by less than 0.01 rad
  const Pose2 p = world.pose();
  EXPECT_NEAR(p.x, 0.5, 1e-4);
  EXPECT_NEAR(p.y, -0.2, 1e-4);
  EXPECT_NEAR(p.theta, 0.3, 1e-4);
  // The left wheel's frame is 0.275 m to the robot's left of the axle midpoint.
  const auto links = world.link_poses();
  const int left = sc.robot.joints[sc.wheels.left_joint].child_link;
  const Eigen::Vector3d offset = links[left].translation() - root.translation();
  EXPECT_NEAR(offset.x(), -0.275 * std::sin(0.3), 1e-4);
  EXPECT_NEAR(offset.y(), 0.275 * std::cos(0.3), 1e-4);
}

TEST(PhysicsKinematics, BlockedWheelShowsUpInTheMeasurement) {
  // A tiny torque limit cannot turn the wheels against the robot's inertia quickly: the measured
  // speed lags far behind what the motor model says, as a real stalled motor would.
  const Scenario sc = load_scenario(kScenarios + "open_loop_straight.yaml", {{"motor.max_torque_Nm", "0.001"}});
  Simulation sim(sc);
  TickRecord r;
  for (int i = 0; i < 100; ++i) r = sim.tick();
  EXPECT_LT(r.wheels.left, 1.0);
  EXPECT_TRUE(r.torque_limited);
}

}  // namespace
}  // namespace trackbench
