// Four-wheel skid steers (issue 21): models/skidbot.urdf, a Jackal-sized robot in the shape
// published skid-steer descriptions have (a massless root, the body on a fixed joint, a massless
// imu link, four wheels on continuous joints below the body), through the command line:
// - its four wheels are found, said on stderr and in scenario.resolved.yaml;
// - open-loop straight within 1 % of r times the wheel angle;
// - the effective track measured by scenarios/skid_steer/measure_track.yaml, against the one
//   isotropic Coulomb friction predicts, and open-loop spins at other speeds within 1 % of the
//   rate it gives;
// - the kinematic plant turns on the effective track, and the metric reads it back;
// - Kanayama on the figure eight under a stated cross-track bound on each plant;
// - one-line errors for keys that cannot hold.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

#include "cli_helpers.h"
#include "sim/robot_model.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace skid_steer_test {
namespace {

namespace fs = std::filesystem;
using testing::csv_columns;
using testing::fresh_dir;
using testing::json_number;
using testing::read_text;
using testing::run_cli;
using testing::tick_at;
using testing::Turned;
using testing::turned_since;
using testing::write_text;
using trackbench::testing::kScenarios;
using trackbench::testing::kSource;

constexpr double kRadius = 0.098;                 // models/skidbot.urdf
constexpr double kHalfWheelbase = 0.131;          // a: the wheels' x
constexpr double kHalfSides = 0.1875;             // b: the wheels' y
const std::string kSkidbot = kSource + "/models/skidbot.urdf";
const std::string kMeasure = kScenarios + "skid_steer/measure_track.yaml";

// An open-loop run of `seconds` at the wheel speeds given (plus `more` keys); its trajectory.csv
// columns, its metrics.json and what it said.
struct OpenLoop {
  testing::CsvColumns c;
  std::string metrics, said;
};
OpenLoop open_loop_run(const fs::path& out, double wl, double wr, const std::string& more = "") {
  const auto r = run_cli("run " + kMeasure + " --set controller.schedule=[[0," + std::to_string(wl) + "," +
                         std::to_string(wr) + "]]" + more + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return {csv_columns(read_text(out / "trajectory.csv")), read_text(out / "metrics.json"), r.output};
}

TEST(SkidSteer, ItsFourWheelsAreFoundInTheUrdfAndSaidOnStderr) {
  const RobotModel m = load_urdf(kSkidbot);
  const DetectedWheels d = detect_wheel_joints(m);
  EXPECT_EQ(d.left, "front_left_wheel_joint");
  EXPECT_EQ(d.right, "front_right_wheel_joint");
  EXPECT_EQ(d.left_coupled, std::vector<std::string>{"rear_left_wheel_joint"});
  EXPECT_EQ(d.right_coupled, std::vector<std::string>{"rear_right_wheel_joint"});
  const WheelJoints w = find_wheels(m, d.left, d.right, d.left_coupled, d.right_coupled);
  EXPECT_TRUE(w.skid_steer());
  EXPECT_NEAR(w.geometry.wheel_radius_m, kRadius, 1e-12);
  EXPECT_NEAR(w.geometry.half_track_m, kHalfSides, 1e-12);
  // The pose is the wheels' centre, not the front axle's midpoint.
  EXPECT_NEAR(w.axle_midpoint.x(), 0.0, 1e-12);
  EXPECT_NEAR(w.axle_midpoint.y(), 0.0, 1e-12);

  const auto dir = fresh_dir("skid_found");
  const OpenLoop run = open_loop_run(dir / "spin", -4.0, 4.0);
  EXPECT_NE(run.said.find("trackbench: robot: a skid steer found in the URDF: left 'front_left_wheel_joint', "
                          "'rear_left_wheel_joint', right 'front_right_wheel_joint', 'rear_right_wheel_joint' (each "
                          "side's wheels take its command); robot.effective_track_m is not given, so the controllers "
                          "and the kinematic plant use the distance between its sides, 0.375 m, but a skid steer "
                          "turns slower than that says: measure it with scenarios/skid_steer/measure_track.yaml and "
                          "set robot.effective_track_m\n"),
            std::string::npos)
      << run.said;
  EXPECT_EQ(run.said.find("no caster found"), std::string::npos) << run.said;  // it stands on its wheels
  const std::string resolved = read_text(dir / "spin" / "scenario.resolved.yaml");
  EXPECT_NE(resolved.find("left_coupled_joints: [\"rear_left_wheel_joint\"]  # found in the URDF: a skid steer"),
            std::string::npos)
      << resolved;
  EXPECT_NE(resolved.find("nominal_track_m: 0.375  # the distance between the sides: robot.effective_track_m is not given"), std::string::npos) << resolved;
}

TEST(SkidSteer, StraightItRollsRTimesTheWheelAngle) {
  // Both sides at 5 rad/s for 20 s; the distance covered after the 2 s start against r times the
  // mean wheel angle.
  const auto dir = fresh_dir("skid_straight");
  const OpenLoop run = open_loop_run(dir / "straight", 5.0, 5.0);
  const auto& c = run.c;
  const std::size_t k0 = tick_at(c, 2.0), k1 = c.at("t").size() - 1;
  const double covered = std::hypot(c.at("x")[k1] - c.at("x")[k0], c.at("y")[k1] - c.at("y")[k0]);
  const Turned w = turned_since(c, 2.0);
  const double rolled = kRadius * (w.left + w.right) / 2.0;
  EXPECT_GT(rolled, 8.0);
  EXPECT_NEAR(covered, rolled, 0.01 * rolled) << "covered " << covered << " m, r times the wheel angle " << rolled;
  EXPECT_LT(std::abs(w.heading), 1e-3);
  // Every wheel of a side turns with the side: the rear wheels carry their share of the drive.
  EXPECT_NEAR(c.at("wl")[k1], 5.0, 0.05);
  EXPECT_NEAR(c.at("wr")[k1], 5.0, 0.05);
}

TEST(SkidSteer, TheMeasuredEffectiveTrackIsNearCoulombsAndSpinsAtOtherSpeedsTurnAtItsRate) {
  // With isotropic Coulomb friction and equal loads on four wheels at (+-a, +-b), a spin in place
  // balances the wheels' driving moment against their sideways skid when b (r w - omega b) =
  // a^2 omega, so omega = r (wr - wl) b / (2 (a^2 + b^2)): an effective track 2 (a^2 + b^2) / b,
  // whatever the speed and the friction coefficient (docs/physics.md); 0.558 m here, 1.49 times
  // the sides' distance, the ratio real Jackals are configured with (1.5). Bullet's pyramid
  // friction (physics.friction_model: auto for a skid steer) bounds the two tangent directions
  // apart, so the force may lie off the slip: measured 0.4896 m, 12 % below. Held within 15 %;
  // Bullet's cone friction measures 1.25 m (+124 %).
  const double coulomb = 2.0 * (kHalfWheelbase * kHalfWheelbase + kHalfSides * kHalfSides) / kHalfSides;
  const auto dir = fresh_dir("skid_track");
  const auto r = run_cli("run " + kMeasure + " --out " + (dir / "measure").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const double measured = json_number(read_text(dir / "measure" / "metrics.json"), "effective_track_m");
  EXPECT_NEAR(measured, coulomb, 0.15 * coulomb) << "measured " << measured << " m, Coulomb's " << coulomb << " m";
  EXPECT_GT(measured, 1.2 * 2.0 * kHalfSides);  // well beyond the 0.375 m between the sides

  // Spins at half and one and a half times the speed: the heading turned over t >= 4 s against
  // r (wr - wl) / B of the measured wheel angles.
  for (const double speed : {2.0, 6.0}) {
    const OpenLoop spin = open_loop_run(dir / ("spin" + std::to_string(static_cast<int>(speed))), -speed, speed);
    const Turned w = turned_since(spin.c, 4.0);
    const double kinematic = kRadius * (w.right - w.left) / measured;
    EXPECT_GT(kinematic, 4.0 * speed);
    EXPECT_NEAR(w.heading, kinematic, 0.01 * kinematic)
        << "at " << speed << " rad/s: turned " << w.heading << " rad, r (wr - wl) / B says " << kinematic;
    // The spin is in place: the wheels' centre stays where it was, within 1 cm.
    const std::size_t k1 = spin.c.at("t").size() - 1;
    EXPECT_LT(std::hypot(spin.c.at("x")[k1], spin.c.at("y")[k1]), 0.01);
  }
}

TEST(SkidSteer, TheKinematicPlantTurnsOnTheEffectiveTrackAndTheMetricReadsItBack) {
  // On the kinematic plant the robot turns at r (wr - wl) / effective_track_m exactly; once the
  // motors are steady (the window starts at 5 s) the metric is that track to round-off.
  const auto dir = fresh_dir("skid_kinematic");
  const OpenLoop run = open_loop_run(dir / "spin", -3.0, 5.0, " --set plant.model=kinematic --set robot.effective_track_m=0.5");
  EXPECT_NEAR(json_number(run.metrics, "effective_track_m"), 0.5, 1e-9) << run.metrics;
  const Turned w = turned_since(run.c, 4.0);
  EXPECT_NEAR(w.heading, kRadius * (w.right - w.left) / 0.5, 1e-9 * std::abs(w.heading));
  // Given the track, it is not said again as missing.
  EXPECT_EQ(run.said.find("effective_track_m is not given"), std::string::npos) << run.said;
  EXPECT_NE(run.said.find("trackbench: robot: a skid steer found in the URDF: left 'front_left_wheel_joint', "
                          "'rear_left_wheel_joint', right 'front_right_wheel_joint', 'rear_right_wheel_joint' (each "
                          "side's wheels take its command), effective track 0.5 m\n"),
            std::string::npos)
      << run.said;
  // A run that does not turn has no effective track to measure.
  const OpenLoop straight = open_loop_run(dir / "straight", 4.0, 4.0, " --set plant.model=kinematic");
  EXPECT_TRUE(std::isnan(json_number(straight.metrics, "effective_track_m"))) << straight.metrics;
  EXPECT_NE(straight.metrics.find("\"effective_track_m\": null"), std::string::npos) << straight.metrics;
}

TEST(SkidSteer, KanayamaTracksTheFigureEightOnTheEffectiveTrack) {
  // scenarios/skid_steer/figure_eight.yaml gives the effective track as measured (0.49 m); the
  // tracking window starts once the 0.1 m start offset is taken up (10 s). On the kinematic
  // plant, which turns exactly as r (wr - wl) / B says, Kanayama keeps within 5 mm of the path
  // (measured 2.4 mm). On Bullet the turn rate of a skidding robot also depends on its heading
  // (the multibody solver bounds friction along fixed world axes: the yaw rate of a spin in place
  // swings by +-26 % over a quarter turn, docs/physics.md), and Kanayama keeps within 10 cm
  // (measured 8.7 cm, at the lobes).
  const auto dir = fresh_dir("skid_eight");
  const auto run = [&](const std::string& name, const std::string& more) {
    const auto r = run_cli("run " + kScenarios + "skid_steer/figure_eight.yaml --entry kanayama --quiet "
                           "--set metrics.window_start_s=10" + more + " --out " + (dir / name).string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return json_number(read_text(dir / name / "metrics.json"), "max_cross_track_m");
  };
  const double kinematic = run("kinematic", " --set plant.model=kinematic");
  const double bullet = run("bullet", "");
  EXPECT_LT(kinematic, 0.005) << "kinematic plant: " << kinematic << " m";
  EXPECT_LT(bullet, 0.10) << "Bullet: " << bullet << " m";
}

TEST(SkidSteer, KeysThatCannotHoldGetOneLineAndExit2) {
  const auto dir = fresh_dir("skid_errors");
  const auto refused = [&](const std::string& sets) {
    const auto r = run_cli("run " + kMeasure + " --quiet " + sets + " --out " + (dir / "out").string());
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    return r.output;
  };
  // A differential drive has no effective track.
  EXPECT_NE(refused("--set robot.urdf=" + kSource + "/models/diffbot.urdf --set robot.effective_track_m=0.6")
                .find("robot.effective_track_m: the robot is a differential drive (two driven wheels), whose track "
                      "is the URDF's; the key is for a skid steer"),
            std::string::npos);
  // A coupled wheel on the other side.
  EXPECT_NE(refused("--set robot.left_wheel_joint=front_left_wheel_joint --set robot.right_wheel_joint=front_right_wheel_joint "
                    "--set robot.left_coupled_joints=[rear_right_wheel_joint]")
                .find("joint 'rear_right_wheel_joint' (robot.left_coupled_joints) is not on the left (+y) side of the "
                      "robot's midline"),
            std::string::npos);
  // A wheel named twice.
  EXPECT_NE(refused("--set robot.left_wheel_joint=front_left_wheel_joint --set robot.right_wheel_joint=front_right_wheel_joint "
                    "--set robot.left_coupled_joints=[front_left_wheel_joint]")
                .find("joint 'front_left_wheel_joint' (robot.left_coupled_joints) is named twice among the driven wheels"),
            std::string::npos);
  // No such joint.
  EXPECT_NE(refused("--set robot.left_coupled_joints=[back_left] --set robot.right_coupled_joints=[rear_right_wheel_joint]")
                .find("no joint named 'back_left' (robot.left_coupled_joints)"),
            std::string::npos);
  // Named as a differential drive, the rear wheels would be dragged: the front pair alone is a
  // diff drive, which the loader takes as given (the user named the wheels), with no track note.
  const auto r = run_cli("run " + kMeasure + " --set robot.left_wheel_joint=front_left_wheel_joint "
                         "--set robot.right_wheel_joint=front_right_wheel_joint --set duration_s=5 --out " +
                         (dir / "named").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("skid steer"), std::string::npos) << r.output;
}

TEST(SkidSteer, FourWheelsOfTwoRadiiAreNotTakenForASkidSteer) {
  // Two drive wheels and two smaller free wheels on their own axle: not a skid steer, and not a
  // single axle pair either; the message names the keys of both readings.
  std::string urdf = read_text(kSkidbot);
  for (const std::string side : {"rear_left", "rear_right"}) {
    const std::string link = "<link name=\"" + side + "_wheel_link\">";
    const std::size_t at = urdf.find(link);
    ASSERT_NE(at, std::string::npos);
    for (int i = 0; i < 2; ++i) {
      const std::size_t r = urdf.find("radius=\"0.098\"", at);
      urdf.replace(r, std::string("radius=\"0.098\"").size(), "radius=\"0.05\"");
    }
  }
  const auto dir = fresh_dir("skid_two_radii");
  const std::string file = write_text(dir / "two_radii.urdf", urdf);
  const auto r = run_cli("run " + kMeasure + " --quiet --set robot.urdf=" + file + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("cannot tell the wheels: 4 joints look like one: 'front_left_wheel_joint', "
                          "'front_right_wheel_joint', 'rear_left_wheel_joint', 'rear_right_wheel_joint'"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("robot.left_coupled_joints and robot.right_coupled_joints"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace skid_steer_test
}  // namespace trackbench
