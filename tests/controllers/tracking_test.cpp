// Every tracking controller in the kinematic closed loop (unicycle + the paper's motor per wheel,
// inner loop none unless stated), on a circle, a figure eight and a straight line.
#include <gtest/gtest.h>

#include <cmath>

#include "controllers/lqr_tracking.h"
#include "controllers/polar.h"
#include "kinematic_sim.h"

namespace trackbench {
namespace {

using testing::KinematicRun;
using testing::KinematicSimConfig;
using testing::make_default_controller;
using testing::run_kinematic;

const char* const kFeedforwardControllers[] = {"lqr_tracking", "kanayama", "pure_pursuit"};

KinematicRun run(const std::string& controller, const Trajectory& traj, const Pose2& start, double duration_s,
                 const std::string& loop = "none") {
  auto c = make_default_controller(controller);
  KinematicSimConfig cfg;
  cfg.start = start;
  cfg.duration_s = duration_s;
  cfg.wheel_loop = loop;
  return run_kinematic(*c, traj, cfg);
}

TEST(Tracking, FeedforwardControllersTrackACircleFromAStartOnTrack) {
  // Radius 1 m, 200 s per lap, starting on the reference: only the motor's lag (~0.1 s at
  // 0.031 m/s: 3 mm) separates robot and reference. Measured: 0.3 mm.
  const auto circle = make_circle(CircleParams{});
  for (const char* name : kFeedforwardControllers) {
    EXPECT_LT(run(name, *circle, {1.0, 0.0, M_PI / 2.0}, 200.0).max_error_norm_m, 0.005) << name;
  }
}

TEST(Tracking, FeedforwardControllersTrackAFigureEight) {
  // a = 1 m, 60 s per lap (peak speed 2 pi sqrt(2) / 60 = 0.15 m/s), started 0.1 m off the path:
  // after the first lap the error must be below 2 cm (measured: lqr 0.7 mm, kanayama 0.1 mm,
  // pure pursuit 13 mm: it cuts the lobes by about v_r lookahead_s).
  FigureEightParams f;
  f.period_s = 60.0;
  const auto eight = make_figure_eight(f);
  Pose2 start = eight->sample(0.0).pose;
  start.y -= 0.1;
  for (const char* name : kFeedforwardControllers) {
    const KinematicRun r = run(name, *eight, start, 120.0);
    EXPECT_LT(r.max_error_after_half_m, 0.02) << name;
    EXPECT_LT(r.max_error_norm_m, 0.11) << name;  // never much worse than the 0.1 m start offset
  }
}

TEST(Tracking, FeedforwardControllersConvergeToAStraightLine) {
  // 0.1 m/s along +x, started 0.2 m to the side: after 100 s within 5 mm (measured: < 0.3 mm).
  LineParams lp;
  lp.speed_mps = 0.1;
  const auto line = make_line(lp);
  for (const char* name : kFeedforwardControllers) {
    const KinematicRun r = run(name, *line, {0.0, 0.2, 0.0}, 100.0);
    EXPECT_LT(r.final_error_m, 0.005) << name;
    // Never further than at the start, but for the first ticks: the reference leaves at 0.1 m/s
    // while the motors spin up (measured overshoot 3 um).
    EXPECT_LE(r.max_error_norm_m, 0.2 + 1e-4) << name;
  }
}

TEST(Tracking, PolarLagsEveryReferenceByAtMostItsSpeedOverKrho) {
  // With no feedforward the polar law moves only while the target is away: v = k_rho rho, so in
  // steady motion rho = v_r / k_rho (circle: 0.0314 / 0.2 = 0.157 m; line at 0.1 m/s: 0.5 m; figure
  // eight: at most 0.148 / 0.2 = 0.74 m). The bound is v_r,max / k_rho plus 2 %.
  const double k_rho = PolarGains{}.k_rho;
  const auto circle = make_circle(CircleParams{});
  const KinematicRun c = run("polar", *circle, {1.0, 0.0, M_PI / 2.0}, 200.0);
  EXPECT_NEAR(c.max_error_after_half_m, circle->sample(0).twist.v / k_rho, 0.02 * 0.157);

  FigureEightParams f;
  f.period_s = 60.0;
  const auto eight = make_figure_eight(f);
  const double v_max_eight = 2.0 * M_PI * std::sqrt(2.0) / 60.0;
  EXPECT_LT(run("polar", *eight, eight->sample(0).pose, 120.0).max_error_norm_m, 1.02 * v_max_eight / k_rho);

  LineParams lp;
  lp.speed_mps = 0.1;
  const auto line = make_line(lp);
  EXPECT_LT(run("polar", *line, {0.0, 0.2, 0.0}, 100.0).max_error_norm_m, 1.02 * 0.1 / k_rho);
}

TEST(Tracking, LqrTrackingBeatsPolarOnThePaperCircle) {
  // The paper's experiment as paper-notes reads it: radius 1 m, 200 s per lap, robot at (1, 0)
  // facing 0 (a quarter turn off the reference heading). Table I: polar 0.198 m, LQR 0.144 m.
  const auto circle = make_circle(CircleParams{});
  for (const char* loop : {"none", "lqr_servo"}) {
    SCOPED_TRACE(loop);
    const KinematicRun polar = run("polar", *circle, {1.0, 0.0, 0.0}, 200.0, loop);
    const KinematicRun lqr = run("lqr_tracking", *circle, {1.0, 0.0, 0.0}, 200.0, loop);
    EXPECT_LT(lqr.max_error_norm_m, polar.max_error_norm_m);
    EXPECT_LT(lqr.axis_max_norm_m, polar.axis_max_norm_m);
    // Measured in this kinematic model (regression, 3 %): polar 0.1575 m (axis 0.2228 m),
    // lqr_tracking 0.1231 m (axis 0.1417 m; max|ex| 7.97 %, max|ey| 11.72 % of the radius).
    EXPECT_NEAR(polar.max_error_norm_m, 0.1575, 0.03 * 0.1575);
    EXPECT_NEAR(lqr.axis_max_norm_m, 0.1417, 0.03 * 0.1417);
  }
}

TEST(Tracking, LqrTrackingRedesignsItsGainOnlyWhenTheReferenceChanges) {
  // Circle: v_r and omega_r constant, one design at reset. Figure eight: omega_r sweeps +-0.3 rad/s,
  // so the gain is recomputed many times (threshold 0.02 rad/s).
  const ControllerEntry* entry = find_controller("lqr_tracking");
  ASSERT_NE(entry, nullptr);
  LqrTrackingController on_circle(LqrTrackingParams{}, 0.01);
  KinematicSimConfig cfg;
  cfg.duration_s = 50.0;
  cfg.start = {1.0, 0.0, M_PI / 2.0};
  run_kinematic(on_circle, *make_circle(CircleParams{}), cfg);
  EXPECT_EQ(on_circle.gain_updates(), 1);
  FigureEightParams f;
  f.period_s = 60.0;
  const auto eight = make_figure_eight(f);
  LqrTrackingController on_eight(LqrTrackingParams{}, 0.01);
  cfg.start = eight->sample(0).pose;
  run_kinematic(on_eight, *eight, cfg);
  EXPECT_GT(on_eight.gain_updates(), 10);
}

TEST(Tracking, EveryTrackingControllerIsCreatedFromTheRegistryWithItsDefaults) {
  for (const char* name : {"polar", "lqr_tracking", "kanayama", "pure_pursuit"}) {
    const ControllerEntry* entry = find_controller(name);
    ASSERT_NE(entry, nullptr) << name;
    for (const ParamSpec& spec : entry->params) {
      EXPECT_FALSE(spec.doc.empty()) << name << "." << spec.key;
      EXPECT_TRUE(spec.default_value.has_value()) << name << "." << spec.key;
    }
    EXPECT_NE(make_default_controller(name), nullptr) << name;
  }
}

TEST(Tracking, PurePursuitAsksForItsLookaheadAndUsesIt) {
  auto pp = make_default_controller("pure_pursuit");
  EXPECT_DOUBLE_EQ(pp->preview_horizon_s(), 2.0);
  // Robot on the reference at (0, 0) facing +x; the preview point 0.2 m ahead and 0.02 m to the
  // left: kappa = 2 * 0.02 / (0.2^2 + 0.02^2) = 0.990099 1/m, v = v_r = 0.1, omega = 0.0990099.
  Observation obs;
  obs.reference.pose = {0.0, 0.0, 0.0};
  obs.reference.twist = {0.1, 0.0};
  obs.preview.pose = {0.2, 0.02, 0.0};
  const Command cmd = pp->step(obs);
  EXPECT_NEAR(cmd.twist.v, 0.1, 1e-12);
  EXPECT_NEAR(cmd.twist.omega, 0.0990099, 1e-7);
}

TEST(Tracking, LqrTrackingRejectsAZeroWeightOnTheLateralError) {
  const ControllerEntry* entry = find_controller("lqr_tracking");
  ParamSet p = defaults_of(entry->params);
  p.set("q", NumberList{1.0, 0.0, 1.0});
  EXPECT_EQ(entry->check(p).rfind("q: ", 0), 0u) << entry->check(p);
  p.set("q", NumberList{1.0, 1.0, 1.0});
  p.set("r", NumberList{1.0, -1.0});
  EXPECT_EQ(entry->check(p), "r: entry 1 must be > 0 (R positive definite)");
}

}  // namespace
}  // namespace trackbench
