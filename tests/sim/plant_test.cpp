// The plant: section (the robot as it really is) and the kinematic plant, through the CLI where
// the user meets them. Each mismatch key is checked by its physical effect against a hand
// calculation. Geometry of models/diffbot.urdf: r = 0.06 m, b = 0.275 m; the paper's motor model
// has a DC gain of 1 (so u = 5 gives 5 rad/s) and Ts = 10 ms.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <vector>

#include "cli_helpers.h"
#include "core/motor_model.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

using testing::fresh_dir;
using testing::read_text;
using testing::run_cli;
using testing::write_text;

using trackbench::testing::kScenarios;
constexpr double kR = 0.06, kB = 0.275, kPeriod = 0.01;

// trajectory.csv as columns by name.
struct Log {
  std::map<std::string, std::vector<double>> col;
  const std::vector<double>& operator[](const std::string& name) const { return col.at(name); }
  std::size_t size() const { return col.at("t").size(); }
};

Log parse_log(const std::string& text) { return Log{testing::csv_columns(text)}; }

// Runs `args` (a scenario and its options) into a fresh folder and returns its trajectory.csv.
Log run_log(const std::string& name, const std::string& args) {
  const auto dir = fresh_dir("plant_" + name);
  const auto r = run_cli("run " + args + " --out " + dir.string() + " --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return parse_log(read_text(dir / "trajectory.csv"));
}

std::vector<double> unwrapped(const std::vector<double>& theta) {
  std::vector<double> out{theta.front()};
  for (std::size_t i = 1; i < theta.size(); ++i) out.push_back(out.back() + std::remainder(theta[i] - theta[i - 1], 2 * M_PI));
  return out;
}

// ---- the kinematic plant against Bullet ----------------------------------------------------------

TEST(KinematicPlant, AgreesWithBulletOnTableIToTwoHundredthsOfAMillimetre) {
  // Measured: polar 2.09e-5 m (at t = 2.8 s, the start transient), LQR 1.72e-5 m; the issue's
  // independent kinematic model agreed to about 2e-5 m. Asserted with 3x margin.
  for (const char* file : {"paper/circle_polar.yaml", "paper/circle_lqr.yaml"}) {
    const std::string name = std::string(file).substr(6, 11);
    const Log bullet = run_log(name + "_bullet", kScenarios + file);
    const Log kinematic = run_log(name + "_kinematic", kScenarios + file + " --set plant.model=kinematic");
    ASSERT_EQ(bullet.size(), 20000u);
    ASSERT_EQ(kinematic.size(), bullet.size());
    double max_xy = 0.0, max_theta = 0.0;
    for (std::size_t k = 0; k < bullet.size(); ++k) {
      max_xy = std::max(max_xy, std::hypot(bullet["x"][k] - kinematic["x"][k], bullet["y"][k] - kinematic["y"][k]));
      max_theta = std::max(max_theta, std::abs(std::remainder(bullet["theta"][k] - kinematic["theta"][k], 2 * M_PI)));
      ASSERT_EQ(kinematic["tau_l"][k], 0.0);
      ASSERT_EQ(kinematic["tau_r"][k], 0.0);
    }
    std::printf("%s: kinematic vs Bullet max |dxy| = %.3g m, max |dtheta| = %.3g rad\n", file, max_xy, max_theta);
    EXPECT_LT(max_xy, 6e-5) << file;
    EXPECT_LT(max_theta, 1e-3) << file;
  }
}

TEST(KinematicPlant, RefusesAPushBecauseItHasNoForces) {
  const auto dir = fresh_dir("plant_kinematic_push");
  const std::string path = write_text(dir / "push.yaml",
                                      "duration_s: 1\nplant: {model: kinematic}\ndisturbance:\n  push_duration_s: 0.5\n"
                                      "  push_force_N: [10, 0]\n");
  const auto r = run_cli("run " + path + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output.rfind(path + ":5: disturbance.push_force_N: plant.model is kinematic, which has no forces", 0), 0u)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(KinematicPlant, RefusesAPayloadBecauseItHasNoMasses) {
  const auto dir = fresh_dir("plant_kinematic_payload");
  const std::string path = write_text(dir / "payload.yaml", "duration_s: 1\nplant:\n  model: kinematic\n  payload_mass_kg: 1\n");
  const auto r = run_cli("run " + path + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output.rfind(path + ":4: plant.payload_mass_kg: plant.model is kinematic, which has no masses", 0), 0u)
      << r.output;
}

// ---- defaults change nothing ---------------------------------------------------------------------

TEST(PlantMismatch, DefaultKeysWrittenOutGiveTheSameBytesAsNone) {
  const auto a = fresh_dir("plant_defaults_none"), b = fresh_dir("plant_defaults_written");
  const std::string base = "run " + kScenarios + "paper/circle_lqr.yaml --quiet --set duration_s=5";
  ASSERT_EQ(run_cli(base + " --out " + a.string()).exit_code, 0);
  ASSERT_EQ(run_cli(base + " --out " + b.string() +
                    " --set plant.model=bullet --set plant.wheel_radius_scale_right=1 --set plant.track_scale=1"
                    " --set plant.motor_bandwidth_scale_left=1 --set plant.motor_gain_scale_right=1"
                    " --set plant.latency_ticks=0 --set plant.encoder_counts_per_rev=0 --set plant.odometry=false")
                .exit_code,
            0);
  EXPECT_EQ(read_text(a / "trajectory.csv"), read_text(b / "trajectory.csv"));
  EXPECT_NE(read_text(a / "scenario.resolved.yaml").find("plant:"), std::string::npos);
}

// ---- each key by its physical effect -------------------------------------------------------------

TEST(PlantMismatch, LargerRightWheelCurvesTheRobotLeftOnTheHandCalculatedRadius) {
  // Both wheels at 5 rad/s, right radius x1.01: v = r w (1.01 + 1) / 2, omega = r w 0.01 / 2b,
  // so R = v / omega = b (2 + 0.01) / 0.01 = 0.275 * 201 = 55.275 m, to the left (omega > 0).
  // The ratio holds through the start transient (both wheels see the same speed profile), so the
  // kinematic plant gives it exactly (measured 55.27503 m); Bullet's start-up slip makes it
  // 55.69 m (0.76 % more).
  for (const char* model : {"kinematic", "bullet"}) {
    const Log log = run_log(std::string("radius_") + model, kScenarios + "open_loop_straight.yaml --set plant.model=" +
                                                               model + " --set plant.wheel_radius_scale_right=1.01");
    double path = 0.0;
    for (std::size_t k = 1; k < log.size(); ++k) path += std::hypot(log["x"][k] - log["x"][k - 1], log["y"][k] - log["y"][k - 1]);
    const double radius = path / log["theta"].back();
    EXPECT_GT(log["y"].back(), 0.05) << model;
    EXPECT_NEAR(radius, kB * 201.0, std::string(model) == "kinematic" ? 1e-3 : 0.015 * kB * 201.0) << model;
  }
}

TEST(PlantMismatch, WiderTrackSlowsTheSpinByOneOverTheScale) {
  // Spin at -+5 rad/s: omega = r (wr - wl) / 2b = 0.06 * 10 / 0.55 = 1.0909 rad/s; a track x1.1
  // gives omega / 1.1 = 0.99174 rad/s. Measured (Bullet, t = 2..10 s): ratio 0.9090909 vs 1/1.1.
  const auto yaw_rate = [](const Log& log) {
    const std::vector<double> th = unwrapped(log["theta"]);
    return (th.back() - th[200]) / (log["t"].back() - log["t"][200]);
  };
  const double nominal = yaw_rate(run_log("spin_nominal", kScenarios + "open_loop_spin.yaml"));
  const double wide = yaw_rate(run_log("spin_wide", kScenarios + "open_loop_spin.yaml --set plant.track_scale=1.1"));
  EXPECT_NEAR(nominal, kR * 10.0 / (2 * kB), 1e-4);
  EXPECT_NEAR(wide / nominal, 1.0 / 1.1, 1e-5);
}

TEST(PlantMismatch, LatencyOfThreeTicksDelaysTheFirstWheelMotionByThreeTicks) {
  // Tick 0's input u = 5 reaches the motors at tick 3, so the first speed is seen at tick 4:
  // y(1) = H1 u = 0.3506 * 5 = 1.753 rad/s, where the run without latency has it at tick 1.
  const Log now = run_log("latency_0", kScenarios + "open_loop_straight.yaml --set duration_s=1");
  const Log late = run_log("latency_3", kScenarios + "open_loop_straight.yaml --set duration_s=1 --set plant.latency_ticks=3");
  EXPECT_NEAR(now["wl"][1], 0.3506 * 5, 1e-3);
  // (At rest Bullet's joints settle into their contacts at about 5e-5 rad/s.)
  for (int k = 0; k <= 3; ++k) EXPECT_NEAR(late["wl"][k], 0.0, 1e-3) << "tick " << k;
  EXPECT_NEAR(late["wl"][4], now["wl"][1], 1e-3);
  // The kinematic plant, at rest until then, runs the same speeds exactly three ticks late.
  const std::string kin = " --set duration_s=1 --set plant.model=kinematic";
  const Log now_k = run_log("latency_0_kin", kScenarios + "open_loop_straight.yaml" + kin);
  const Log late_k = run_log("latency_3_kin", kScenarios + "open_loop_straight.yaml --set plant.latency_ticks=3" + kin);
  for (std::size_t k = 0; k + 3 < late_k.size(); ++k) ASSERT_EQ(late_k["wr"][k + 3], now_k["wr"][k]) << "tick " << k;
}

TEST(PlantMismatch, EncoderSpeedsAreWholeCountsPerPeriod) {
  // 360 counts per revolution over 10 ms: a count is 2 pi / 360 / 0.01 = 1.7453 rad/s of speed,
  // so every measured speed is a whole multiple of it; averaged over the last 5 s the counts
  // still give the true 5 rad/s to within one count over 500 ticks (0.0035 rad/s) and ripple.
  const Log log = run_log("encoder", kScenarios + "open_loop_straight.yaml --set plant.encoder_counts_per_rev=360");
  const double q = 2 * M_PI / 360 / kPeriod;
  double sum = 0.0;
  for (std::size_t k = 0; k < log.size(); ++k) {
    for (const char* w : {"wl", "wr"}) ASSERT_NEAR(log[w][k] / q, std::round(log[w][k] / q), 1e-9) << w << " tick " << k;
    if (k >= 500) sum += log["wl"][k];
  }
  EXPECT_NEAR(sum / static_cast<double>(log.size() - 500), 5.0, 0.01);
}

TEST(PlantMismatch, OdometryWithALargerRightWheelLetsTheTrueHeadingDriftFromTheBelief) {
  // Kanayama on the line, right wheel x1.02 and the pose dead-reckoned with the nominal r. The
  // controller believes theta_b = int r (wr - wl) / 2b dt; the robot turns by
  // int r (1.02 wr - wl) / 2b dt, so truth - belief = 0.01 (r / b) int wr dt (about 0.145 rad for
  // the 4 m of the run). The belief is computed from the logged wheel speeds just as the
  // odometry does (trapezoid per period).
  const std::string args = kScenarios + "line.yaml --entry kanayama --set plant.model=kinematic --set plant.wheel_radius_scale_right=1.02";
  const Log log = run_log("odometry_on", args + " --set plant.odometry=true");
  double belief = log["theta"][0], right_turn = 0.0;
  for (std::size_t k = 1; k < log.size(); ++k) {
    const double dl = 0.5 * (log["wl"][k] + log["wl"][k - 1]) * kPeriod, dr = 0.5 * (log["wr"][k] + log["wr"][k - 1]) * kPeriod;
    belief += kR * (dr - dl) / (2 * kB);
    right_turn += dr;
  }
  const double drift = unwrapped(log["theta"]).back() - belief;
  EXPECT_NEAR(drift, 0.01 * kR / kB * right_turn, 0.002);
  EXPECT_GT(drift, 0.1);
  // The controller keeps its belief on the line while the true robot leaves it; with the true
  // pose it corrects the mismatch.
  const Log truth = run_log("odometry_off", args);
  EXPECT_GT(std::abs(log["ey"].back()), 0.1);
  EXPECT_LT(std::abs(truth["ey"].back()), 0.02);
}

TEST(PlantMismatch, MotorGainScaleGivesTheScaledSteadyStateSpeed) {
  // DC gain 1 x 0.9: u = 5 settles at 0.9 * 5 = 4.5 rad/s on the left; the right stays at 5.
  const Log log = run_log("gain", kScenarios + "open_loop_straight.yaml --set plant.motor_gain_scale_left=0.9");
  EXPECT_NEAR(log["wl"].back(), 4.5, 1e-3);
  EXPECT_NEAR(log["wr"].back(), 5.0, 1e-3);
}

TEST(PlantMismatch, BandwidthScaleTwoRunsTheStepResponseTwiceAsFast) {
  // Time scaled by 2 at the same damping and DC gain: the zero-order-hold step response of the
  // scaled model at sample k is the nominal one at sample 2 k (the continuous response at 2 k Ts).
  const std::string args = kScenarios + "open_loop_straight.yaml --set duration_s=1 --set plant.model=kinematic";
  const Log nominal = run_log("bandwidth_1", args);
  const Log fast = run_log("bandwidth_2", args + " --set plant.motor_bandwidth_scale_left=2");
  for (std::size_t k = 0; 2 * k < nominal.size(); ++k) ASSERT_NEAR(fast["wl"][k], nominal["wl"][2 * k], 1e-9) << "sample " << k;
  EXPECT_EQ(fast["wr"], nominal["wr"]);
}

TEST(PlantMismatch, PayloadAddsItsMassTimesTheAccelerationToTheWheelTorques) {
  // A 2 s ramp to 5 rad/s: wheel acceleration alpha = 2.5 rad/s^2, robot a = r alpha. The two
  // wheels together push the extra 3 kg with r * m a = r^2 m alpha = 0.0036 * 3 * 2.5
  // = 0.0270 N m more (mean over t = 0.5..1.5 s). Measured 0.02698 N m.
  const std::string args = kScenarios + "open_loop_straight.yaml --set controller.ramp_s=2 --set duration_s=4";
  const Log empty = run_log("payload_0", args);
  const Log loaded = run_log("payload_3", args + " --set plant.payload_mass_kg=3 --set \"plant.payload_position_m=[0,0,0.05]\"");
  double extra = 0.0;
  for (std::size_t k = 50; k < 150; ++k)
    extra += (loaded["tau_l"][k] + loaded["tau_r"][k]) - (empty["tau_l"][k] + empty["tau_r"][k]);
  EXPECT_NEAR(extra / 100, kR * kR * 3 * 2.5, 0.0015);
}

// ---- the motor model scaling ---------------------------------------------------------------------

TEST(ScaledMotorModel, ScaleOneKeepsTheMatricesBitForBit) {
  const MotorModelParams p = paper_motor_model();
  const MotorModelParams s = scaled_motor_model(p, 1.0, 1.0);
  EXPECT_EQ(std::memcmp(p.G.data(), s.G.data(), sizeof(double) * 4), 0);
  EXPECT_EQ(std::memcmp(p.H.data(), s.H.data(), sizeof(double) * 2), 0);
  // And through the logarithm and back, a scale next to 1 gives the model to round-off.
  const MotorModelParams near = scaled_motor_model(p, 1.0, 1.0 + 1e-12);
  EXPECT_LT((near.G - p.G).norm(), 1e-9);
  EXPECT_LT((near.H - p.H).norm(), 1e-9);
}

TEST(ScaledMotorModel, BandwidthTwoIsTwoSamplesOfTheNominalModel) {
  // expm(2 A Ts) = G^2 and the hold over 2 Ts gives H' = G H + H; the DC gain stays 1.
  const MotorModelParams p = paper_motor_model();
  const MotorModelParams s = scaled_motor_model(p, 1.0, 2.0);
  EXPECT_LT((s.G - p.G * p.G).norm(), 1e-9);
  EXPECT_LT((s.H - (p.G * p.H + p.H)).norm(), 1e-9);
  EXPECT_NEAR(s.dc_gain(), p.dc_gain(), 1e-9);
  EXPECT_NEAR(scaled_motor_model(p, 0.9, 1.0).dc_gain(), 0.9 * p.dc_gain(), 1e-12);
}

TEST(ScaledMotorModel, RefusesAModelWithoutARealLogarithmNamingTheKey) {
  // An eigenvalue of G at -0.5: a sign flip every sample, which no continuous model sampled
  // with a hold produces.
  const auto dir = fresh_dir("plant_no_log");
  const std::string path = write_text(dir / "neg.yaml",
                                      "duration_s: 1\nmotor:\n  G: [[-0.5, 0], [0, 0.5]]\n  H: [1, 1]\nplant:\n"
                                      "  motor_bandwidth_scale_left: 2\n");
  const auto r = run_cli("run " + path + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output.rfind(path + ":6: plant.motor_bandwidth_scale_left: cannot scale the motor model", 0), 0u) << r.output;
  EXPECT_NE(r.output.find("no real matrix logarithm"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace trackbench
