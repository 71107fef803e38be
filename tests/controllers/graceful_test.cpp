// graceful: the curvature law against hand-computed values, its speed rule, and the convergence it
// guarantees (controllers/graceful.h): to a fixed target pose from several starts, z = delta - delta*
// decreasing monotonically on the way; then the controller on timed references.
#include <gtest/gtest.h>

#include <cmath>

#include "controllers/graceful.h"
#include "core/kinematics.h"
#include "core/trajectory.h"
#include "kinematic_sim.h"

namespace trackbench {
namespace {

TEST(Graceful, EgocentricPolarCoordinatesFollowNav2sConvention) {
  // Target 1 ahead and 1 to the left facing +y: line of sight at pi/4.
  const EgoPolar e = ego_polar({0.0, 0.0, 0.0}, {1.0, 1.0, M_PI / 2});
  EXPECT_NEAR(e.r, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(e.phi, M_PI / 4, 1e-12);     // theta_T - los
  EXPECT_NEAR(e.delta, -M_PI / 4, 1e-12);  // theta_R - los
}

TEST(Graceful, CurvatureMatchesHandComputedValues) {
  // k_phi = 2, k_delta = 1 (Nav2's defaults).
  EXPECT_EQ(graceful_curvature({1.0, 0.0, 0.0}, 2.0, 1.0), 0.0);  // target dead ahead, aligned
  // r = 2, phi = 0, delta = 0.5: -(0.5 + 3 sin 0.5) / 2 = -(0.5 + 1.4382766) / 2 = -0.9691383
  EXPECT_NEAR(graceful_curvature({2.0, 0.0, 0.5}, 2.0, 1.0), -(0.5 + 3.0 * std::sin(0.5)) / 2.0, 1e-15);
  EXPECT_NEAR(graceful_curvature({2.0, 0.0, 0.5}, 2.0, 1.0), -0.9691383, 1e-7);
  // r = 1, phi = 0.5, delta = 0: -(0 - atan(-1)) = -pi/4: a target turned left is approached from its right.
  EXPECT_NEAR(graceful_curvature({1.0, 0.5, 0.0}, 2.0, 1.0), -M_PI / 4, 1e-15);
  // r = 0.5, phi = -0.3, delta = 0.2, k_phi = 3, k_delta = 2:
  //   2 (0.2 - atan(0.9)) + (1 + 3 / 1.81) sin 0.2 = -1.06558 + 0.52797 = -0.53761; kappa = 1.07521.
  const double expected = -(2.0 * (0.2 - std::atan(0.9)) + (1.0 + 3.0 / 1.81) * std::sin(0.2)) / 0.5;
  EXPECT_NEAR(graceful_curvature({0.5, -0.3, 0.2}, 3.0, 2.0), expected, 1e-15);
  EXPECT_NEAR(expected, 1.0752, 1e-3);
}

TEST(Graceful, SpeedRuleDropsWithCurvatureAndNearTheTargetAndKeepsTheCurvature) {
  GracefulParams p;  // v_max 0.5, beta 0.4, lambda 2, slowdown 1.5, omega max 1.0
  const ControllerSetup setup;
  // Far and aligned: full speed.
  EXPECT_NEAR(graceful_twist({5.0, 0.0, 0.0}, p, setup).v, 0.5, 1e-15);
  // kappa = -0.969 at r = 2: v = 0.5 / (1 + 0.4 kappa^2) = 0.363; omega = kappa v = -0.352.
  const EgoPolar e{2.0, 0.0, 0.5};
  const double kappa = graceful_curvature(e, p.k_phi, p.k_delta);
  const Twist2 a = graceful_twist(e, p, setup);
  EXPECT_NEAR(a.v, 0.5 / (1.0 + 0.4 * kappa * kappa), 1e-15);
  EXPECT_NEAR(a.omega, kappa * a.v, 1e-15);
  // r = 0.3 aligned: v = 0.5 * 0.3 / 1.5 = 0.1.
  EXPECT_NEAR(graceful_twist({0.3, 0.0, 0.0}, p, setup).v, 0.1, 1e-15);
  // A tight turn with beta = 0 at r = 1.5: v = 0.5, kappa = -(1.2 + 3 sin 1.2) / 1.5 = -2.66, so
  // omega = -1.33 is capped at -1.0 and v = omega / kappa = 0.375 keeps the curvature.
  p.beta = 0.0;
  const EgoPolar tight{1.5, 0.0, 1.2};
  const double k2 = graceful_curvature(tight, p.k_phi, p.k_delta);
  const Twist2 b = graceful_twist(tight, p, setup);
  EXPECT_NEAR(std::abs(b.omega), 1.0, 1e-15);
  EXPECT_NEAR(b.omega / b.v, k2, 1e-12);
}

// The law on a fixed target with the ideal unicycle, dt = 10 ms, until r < 1 cm.
struct ConvergenceRun {
  bool arrived = false;
  double heading_error = 0.0;   // at arrival
  double worst_z_rise = 0.0;    // the largest step-to-step increase of |z|
  double t = 0.0;
};
ConvergenceRun converge(const Pose2& start, const Pose2& target, const GracefulParams& p) {
  const ControllerSetup setup;
  ConvergenceRun run;
  Pose2 pose = start;
  const double dt = 0.01;
  double z_prev = -1.0;
  for (; run.t < 200.0; run.t += dt) {
    const EgoPolar e = ego_polar(pose, target);
    // Not wrapped: the law acts on delta in (-pi, pi] minus delta* in (-pi/2, pi/2) as they are.
    const double z = std::abs(e.delta - std::atan(-p.k_phi * e.phi));
    if (z_prev >= 0.0) run.worst_z_rise = std::max(run.worst_z_rise, z - z_prev);
    z_prev = z;
    if (e.r < 0.01) {
      run.arrived = true;
      run.heading_error = std::abs(wrap_angle(pose.theta - target.theta));
      return run;
    }
    pose = integrate_unicycle(pose, graceful_twist(e, p, setup), dt);
  }
  return run;
}

TEST(Graceful, ConvergesToAFixedTargetPoseFromSeveralStarts) {
  // z' = -k_delta (v / r) z makes |z| fall at every step: an Euler step of the unicycle multiplies z
  // by about 1 - k_delta v dt / r > 0 (v dt / r <= dt / 3 s here), so |z| never rises (1e-12: rounding).
  // On z = 0, phi ~ r^k_phi and z ~ r^k_delta
  // as r -> 0 (dphi/dr = k_phi phi / r, dz/dr >= k_delta z / r), so on arrival at r = 1 cm from r0 = 2 m
  // the heading error delta - phi is below about pi (0.01 / 2)^1 + small = 0.016 rad: the bound is 0.05 rad.
  GracefulParams p;
  const Pose2 target{0.0, 0.0, 0.0};
  const Pose2 starts[] = {{-2.0, 0.0, 0.0}, {-2.0, 1.0, M_PI / 2}, {0.0, 2.0, M_PI}, {-1.4, -1.4, -M_PI / 2},
                          {1.5, 1.3, 0.3}, {0.0, -2.0, 0.0}};
  for (const Pose2& s : starts) {
    const ConvergenceRun r = converge(s, target, p);
    EXPECT_TRUE(r.arrived) << s.x << "," << s.y << "," << s.theta;
    EXPECT_LT(r.heading_error, 0.05) << s.x << "," << s.y << "," << s.theta;
    EXPECT_LT(r.worst_z_rise, 1e-12) << s.x << "," << s.y << "," << s.theta;
  }
}

TEST(Graceful, OnTheManifoldZZeroTheLyapunovFunctionDecreases) {
  // Started on z = 0 (delta = atan(-k_phi phi)), z stays 0 (z' = -k_delta (v/r) z; Euler's steps leave
  // it at the order of v dt / r <= 0.5 * 0.01 / 0.5 = 0.01 rad, where their O(dt^2) error balances the
  // decay), and
  // V = (r^2 + phi^2) / 2 has V' = -r v cos(delta) - (v / r) phi sin(atan(k_phi phi)) <= 0, since
  // |delta| < pi/2 there. Checked at every 10 ms Euler step (1e-9: the step's second-order terms are
  // (v dt)^2 ~ 2.5e-5 m^2 times cos-weighted factors that only lower V; a rise would be a wrong sign).
  const GracefulParams p;
  const ControllerSetup setup;
  const Pose2 target{0.0, 0.0, 0.0};
  for (const double r0 : {0.5, 2.0}) {
    for (const double phi0 : {-2.5, -1.0, 0.3, 1.5, 3.0}) {
      // The robot where the line of sight b = theta_T - phi puts it, heading delta + b.
      const double b = target.theta - phi0;
      const double delta0 = std::atan(-p.k_phi * phi0);
      Pose2 pose{target.x - r0 * std::cos(b), target.y - r0 * std::sin(b), delta0 + b};
      double v_prev = 0.5 * (r0 * r0 + phi0 * phi0), worst_rise = 0.0, worst_z = 0.0;
      for (int k = 0; k < 20000; ++k) {
        const EgoPolar e = ego_polar(pose, target);
        if (e.r < 0.01) break;
        const double v = 0.5 * (e.r * e.r + e.phi * e.phi);
        worst_rise = std::max(worst_rise, v - v_prev);
        worst_z = std::max(worst_z, std::abs(e.delta - std::atan(-p.k_phi * e.phi)));
        v_prev = v;
        pose = integrate_unicycle(pose, graceful_twist(e, p, setup), 0.01);
      }
      EXPECT_LT(ego_polar(pose, target).r, 0.01) << r0 << " " << phi0;
      EXPECT_LT(worst_z, 0.01) << r0 << " " << phi0;
      EXPECT_LE(worst_rise, 1e-9) << r0 << " " << phi0;
    }
  }
}

TEST(Graceful, TracksTimedReferences) {
  // A pose stabiliser, not a tracker: no feed-forward, the target lookahead_time ahead. On a line the
  // slow-down rule settles the robot level with the reference (graceful.h), so the final error goes to
  // the motor lag's (5 mm as the feed-forward controllers' bound in tracking_test.cpp). On the figure eight
  // the chord to a target 3 s (up to 0.44 m) ahead cuts the lobes and the curvature term slows the robot
  // there: the bound is the start offset, 0.1 m, after the first lap - it converges and stays.
  FigureEightParams f;
  f.period_s = 60.0;
  const auto eight = make_figure_eight(f);
  Pose2 start = eight->sample(0.0).pose;
  start.y -= 0.1;
  auto c = testing::make_default_controller("graceful");
  testing::KinematicSimConfig cfg;
  cfg.start = start;
  cfg.duration_s = 120.0;
  const testing::KinematicRun r = testing::run_kinematic(*c, *eight, cfg);
  EXPECT_LT(r.max_error_after_half_m, 0.1);
  EXPECT_LT(r.max_error_norm_m, 0.11);
  LineParams lp;
  lp.speed_mps = 0.1;
  const auto line = make_line(lp);
  auto c2 = testing::make_default_controller("graceful");
  cfg.start = {0.0, 0.2, 0.0};
  cfg.duration_s = 100.0;
  const testing::KinematicRun l = testing::run_kinematic(*c2, *line, cfg);
  EXPECT_LT(l.final_error_m, 0.005);
  EXPECT_LT(l.max_error_norm_m, 0.2 + 0.01);
}

}  // namespace
}  // namespace trackbench
