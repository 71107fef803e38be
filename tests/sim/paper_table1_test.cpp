// Table I of the paper, reproduced on the real physics (scenarios/paper/). The bands come from
// the analysis of each law on this circle, not from a recorded run:
//  * polar: the law has no feedforward, so on a circle of radius R run at speed v_r it settles at
//    a lag rho* where the target's speed is matched, v_r = k_rho rho* cos(alpha*), with alpha*
//    small here (rho* << R): rho* ~ v_r / k_rho = (2 pi / 200) / 0.2 = 0.1571 m. That lag sweeps
//    round the circle, so max |ex| and max |ey| both reach it and Table I's figure (the norm of
//    the per-axis maxima) is sqrt(2) rho* = 0.2221 m. Band: +-5 %, for the second-order terms
//    of the curvature and what the motor dynamics and the contact add.
//  * lqr: with feedforward the steady error is ~0; the maximum is the start transient from a
//    heading a quarter turn off the reference. The same law on the kinematic unicycle with the
//    paper's motor model (tests/controllers/tracking_test.cpp) peaks at 0.1235 m; band +-10 %
//    for the physics (slip of the first turn, robot inertia).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "sim/run.h"
#include "sim/scenario.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

const std::string kPaper = trackbench::testing::source_dir() + "/scenarios/paper/";

std::map<std::string, double> metrics_of(const Scenario& sc) {
  const RunResult r = run_scenario(sc, RunOptions{});
  std::map<std::string, double> m;
  for (const auto& [k, v] : r.metrics) m[k] = v;
  return m;
}

// The Table I bands above; returns what falls outside them (empty when the row reproduces).
std::vector<std::string> polar_band_violations(const std::map<std::string, double>& m) {
  const double lag = (2.0 * M_PI / 200.0) / 0.2;
  std::vector<std::string> bad;
  if (std::abs(m.at("max_error_norm_m") - lag) > 0.05 * lag) bad.push_back("max_error_norm_m " + std::to_string(m.at("max_error_norm_m")));
  const double axis = std::sqrt(2.0) * lag;
  if (std::abs(m.at("run_axis_max_norm_m") - axis) > 0.05 * axis) bad.push_back("run_axis_max_norm_m " + std::to_string(m.at("run_axis_max_norm_m")));
  return bad;
}

std::vector<std::string> lqr_band_violations(const std::map<std::string, double>& m) {
  std::vector<std::string> bad;
  if (std::abs(m.at("run_max_error_norm_m") - 0.1235) > 0.1 * 0.1235) bad.push_back("run_max_error_norm_m " + std::to_string(m.at("run_max_error_norm_m")));
  return bad;
}

// One test for the whole table: ctest runs every test in its own process, and the two 200 s
// runs are the expensive part.
TEST(PaperTable1, ReproducesTableOneInPhysics) {
  const auto polar = metrics_of(load_scenario(kPaper + "circle_polar.yaml"));
  const auto lqr = metrics_of(load_scenario(kPaper + "circle_lqr.yaml"));

  // Each row lies in its band (derived above).
  const auto polar_bad = polar_band_violations(polar);
  EXPECT_TRUE(polar_bad.empty()) << "polar outside its band: " << polar_bad.front();
  const auto lqr_bad = lqr_band_violations(lqr);
  EXPECT_TRUE(lqr_bad.empty()) << "lqr outside its band: " << lqr_bad.front();

  // LQR tracks better than polar, as in the paper.
  EXPECT_LT(lqr.at("run_axis_max_norm_m"), polar.at("run_axis_max_norm_m"));
  EXPECT_LT(lqr.at("max_error_norm_m"), polar.at("max_error_norm_m"));
  EXPECT_LT(lqr.at("rms_error_m"), 0.5 * polar.at("rms_error_m"));

  // The paper's 0.198 m (polar) and 0.144 m (LQR), read as the norm of the per-axis maxima. The
  // paper gives no speed or start pose, so 15 % is what the choice in circle_polar.yaml can
  // promise; docs/paper-reproduction.md shows the figures side by side.
  EXPECT_NEAR(polar.at("run_axis_max_norm_m"), 0.198, 0.15 * 0.198);
  EXPECT_NEAR(lqr.at("run_axis_max_norm_m"), 0.144, 0.15 * 0.144);

  // Both start on the circle facing +x while the reference heads +y: over the whole run the
  // heading error's maximum is that start, pi/2, for both laws; it says nothing of tracking.
  // (A little more, as the reference turns at 0.0314 rad/s before the robot's turn catches up.)
  EXPECT_NEAR(polar.at("run_max_heading_error_rad"), M_PI / 2, 2e-3);
  EXPECT_NEAR(lqr.at("run_max_heading_error_rad"), M_PI / 2, 2e-3);
  // Over the tracking window (from 50 s, a quarter of the run) it is what each law holds. Polar
  // trails the target by the arc rho* at its steady lag, so its heading is behind the reference's
  // by the angle of that arc, rho* / R = 0.1571 rad (+-5 %, as the lag). LQR has feedforward: its
  // steady error is ~0, and what is left at 50 s of the start transient is small (measured
  // 0.0133 m and 0.0076 rad; bounded at 0.02 m and 0.02 rad, a sixth of its whole-run maximum).
  EXPECT_EQ(lqr.at("window_start_s"), 50.0);
  const double lag = (2.0 * M_PI / 200.0) / 0.2;
  EXPECT_NEAR(polar.at("max_heading_error_rad"), lag / 1.0, 0.05 * lag);
  EXPECT_LT(lqr.at("max_heading_error_rad"), 0.02);
  EXPECT_LT(lqr.at("max_error_norm_m"), 0.02);

  // The comparison is of the control laws, not of saturation.
  for (const auto* m : {&polar, &lqr}) {
    EXPECT_EQ(m->at("time_at_speed_limit_s"), 0.0);
    EXPECT_EQ(m->at("time_at_torque_limit_s"), 0.0);
  }
}

TEST(PaperTable1Guard, PolarGainWithTheWrongSignIsRefusedAtLoad) {
  EXPECT_THROW(load_scenario(kPaper + "circle_polar.yaml", {{"controller.k_alpha", "-0.39"}}), std::exception);
}

TEST(PaperTable1Guard, PolarGainWithTheWrongSignFailsTheBand) {
  // Past the loader's check (set directly on the validated scenario), the broken law must not
  // pass the Table I band: this is what proves the band can fail. A shorter run is enough.
  Scenario sc = load_scenario(kPaper + "circle_polar.yaml", {{"duration_s", "60"}});
  sc.controller.params.set("k_alpha", -0.39);
  EXPECT_FALSE(polar_band_violations(metrics_of(sc)).empty());
}

}  // namespace
}  // namespace trackbench
