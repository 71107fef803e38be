// The ground: section (issue 11, item 5) as a user meets it, through the CLI: a slope costs the
// wheels the torque statics says, a robot left on it stays or rolls as the forces say, a plank
// lifts the chassis by its height, a tall box is a wall, bad keys are one line and nothing
// written, and runs repeat bit for bit. The geometry shared by the physics and the frames is
// tested alone first.
#include "sim/ground.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <vector>

#include "cli_helpers.h"
#include "sim/scenario.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::json_number;
using testing::read_text;
using testing::run_cli;
using testing::write_text;

// Open loop at 0.3 m/s along the surface after a 1 s ramp, 4 s: the last 2 s are at constant speed.
constexpr const char* kDrive = R"(duration_s: 4
initial_pose: {x: 0, y: 0, theta: 0}
reference: {type: line, speed_mps: 0.3}
controller: {name: open_loop, mode: twist, schedule: [[0, 0.3, 0]], ramp_s: 1.0}
)";

// Kanayama on a line along x at 0.2 m/s through the lqr_servo loops, 10 s; the robot reaches a
// box at x = 1 m (its near face at 0.85 m) at about t = 4 s.
constexpr const char* kLine = R"(duration_s: 10
initial_pose: {x: 0, y: 0, theta: 0}
reference: {type: line, speed_mps: 0.2}
inner_loop: {name: lqr_servo}
controller: {name: kanayama}
metrics: {window_start_s: 3.5, window_end_s: 8}
)";

// trajectory.csv by column name.
struct Log {
  std::map<std::string, std::vector<double>> column;
  double mean(const std::string& name, double t_from, double t_to) const {
    double sum = 0.0;
    int n = 0;
    const auto& t = column.at("t");
    for (std::size_t i = 0; i < t.size(); ++i)
      if (t[i] >= t_from && t[i] < t_to) {
        sum += column.at(name)[i];
        ++n;
      }
    return n > 0 ? sum / n : std::nan("");
  }
};

Log read_log(const fs::path& csv) { return Log{testing::csv_columns(read_text(csv))}; }

struct CliRun {
  testing::CliResult cli;
  fs::path dir;
  std::string metrics;
  Log log;
};

CliRun run(const std::string& test, const std::string& yaml, const std::string& sets = "") {
  const fs::path dir = fresh_dir("ground_" + test);
  const std::string file = write_text(dir / "s.yaml", yaml);
  CliRun r{run_cli("run " + file + " --quiet --out " + (dir / "out").string() + " " + sets), dir / "out", "", {}};
  if (r.cli.exit_code == 0) {
    r.metrics = read_text(r.dir / "metrics.json");
    r.log = read_log(r.dir / "trajectory.csv");
  }
  return r;
}

// The stock robot's mass, wheel radius and wheel inertia about its axle, from its URDF.
struct RobotFacts {
  double mass_kg, wheel_radius_m, wheel_inertia_kgm2;
};
RobotFacts diffbot() {
  const Scenario sc = load_scenario(trackbench::testing::source_dir() + "/scenarios/open_loop_straight.yaml");
  const LinkModel& wheel = sc.robot.links[static_cast<std::size_t>(sc.robot.joints[sc.wheels.left_joint].child_link)];
  return {sc.robot.total_mass_kg(), sc.wheels.geometry.wheel_radius_m, wheel.inertia(1, 1)};
}

constexpr double kGravity = 9.81;

// ---- geometry ----------------------------------------------------------------------------------

TEST(GroundGeometry, ASurfaceFrameLiesInThePlaneAndProjectsToThePlanarPoseItWasMadeFrom) {
  Ground g;
  g.slope_rad = 0.3;
  g.uphill_heading_rad = 0.7;
  const Eigen::Isometry3d f = g.surface_frame(1.5, -2.0, 2.0);
  EXPECT_NEAR(f.translation().z(), std::tan(0.3) * (1.5 * std::cos(0.7) - 2.0 * std::sin(0.7)), 1e-12);
  EXPECT_NEAR(f.translation().z(), g.height_at(1.5, -2.0), 1e-15);
  EXPECT_NEAR(std::atan2(f.linear()(1, 0), f.linear()(0, 0)), 2.0, 1e-12);  // heading seen from above
  EXPECT_NEAR(g.normal().dot(f.linear().col(0)), 0.0, 1e-12);               // x in the plane
  EXPECT_NEAR((f.linear().col(2) - g.normal()).norm(), 0.0, 1e-12);         // z along the normal
  EXPECT_NEAR(std::acos(g.normal().z()), 0.3, 1e-12);                       // the plane's angle
  EXPECT_NEAR((f.linear().transpose() * f.linear() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
}

TEST(GroundGeometry, ABoxFootprintIsItsRotatedRectangleOnTheLevelAndOverlapsExcludeTouching) {
  Ground g;
  GroundBox b;
  b.size_m = {0.4, 0.2, 0.1};
  b.position_m = {1.0, 2.0};
  b.yaw_rad = M_PI / 2;
  const auto fp = g.box_footprint(b);
  ASSERT_EQ(fp.size(), 4u);
  Eigen::AlignedBox2d bounds;
  for (const auto& p : fp) bounds.extend(p);
  // Turned by 90 degrees: 0.2 along x, 0.4 along y.
  EXPECT_NEAR(bounds.sizes().x(), 0.2, 1e-12);
  EXPECT_NEAR(bounds.sizes().y(), 0.4, 1e-12);
  EXPECT_NEAR(g.box_pose(b).translation().z(), 0.05, 1e-15);
  const std::vector<Eigen::Vector2d> touching{{1.1, 1.0}, {2.0, 1.0}, {2.0, 3.0}, {1.1, 3.0}};
  const std::vector<Eigen::Vector2d> inside{{1.05, 1.0}, {2.0, 1.0}, {2.0, 3.0}, {1.05, 3.0}};
  EXPECT_FALSE(convex_polygons_overlap(fp, touching));
  EXPECT_TRUE(convex_polygons_overlap(fp, inside));
}

// ---- slope -------------------------------------------------------------------------------------

TEST(GroundSlope, ClimbingAtConstantSpeedCostsEachWheelMgSinAROverTwoMoreThanTheLevelAndDescendingAsMuchLess) {
  // Statics along the slope at constant speed: the two tyres push m g sin(a) between them, so
  // each wheel's torque is m g sin(a) r / 2 = 2.95 * 9.81 * sin(0.2) * 0.06 / 2 = 0.1725 N m
  // (the caster is frictionless and takes no share). On the level floor there is no rolling
  // resistance (rolling friction 0, docs/physics.md): the torque there is the solver's ripple,
  // measured |mean| 2e-6 N m and peaks 3.5e-4 N m. Tolerance 1e-3 N m (0.6 %), three times those
  // peaks: what is left over is the slope's term, or the test fails.
  const RobotFacts robot = diffbot();
  const double a = 0.2;
  const double expected = robot.mass_kg * kGravity * std::sin(a) * robot.wheel_radius_m / 2.0;
  const CliRun level = run("level", kDrive);
  const CliRun up = run("up", kDrive, "--set ground.slope_rad=0.2");
  const CliRun down = run("down", kDrive, "--set ground.slope_rad=-0.2");
  ASSERT_EQ(level.cli.exit_code, 0) << level.cli.output;
  ASSERT_EQ(up.cli.exit_code, 0) << up.cli.output;
  ASSERT_EQ(down.cli.exit_code, 0) << down.cli.output;
  for (const char* wheel : {"tau_l", "tau_r"}) {
    const double flat = level.log.mean(wheel, 2.0, 4.0);
    EXPECT_NEAR(flat, 0.0, 3.5e-4) << wheel;
    EXPECT_NEAR(up.log.mean(wheel, 2.0, 4.0) - flat, expected, 1e-3) << wheel;
    EXPECT_NEAR(down.log.mean(wheel, 2.0, 4.0) - flat, -expected, 1e-3) << wheel;
  }
  // The pose is the planar projection: 0.3 m/s along the surface is 0.3 cos(0.2) m/s in x, so
  // the run ends short of the level one by the factor cos(0.2) = 0.980 (to 1 mm of 1 m).
  EXPECT_NEAR(json_number(up.metrics, "final_x_m"), std::cos(a) * json_number(level.metrics, "final_x_m"), 1e-3);
}

TEST(GroundSlope, ARobotLeftAtZeroCommandStaysWhereItStartsHeldByTheStaticTorque) {
  // Zero wheel speeds: the joint motors hold the wheels with m g sin(a) r / 2 = 0.1725 N m each,
  // well inside the 2 N m limit, and friction (mu = 1 > tan(0.2)) holds the tyres. The joint
  // motor's constraint gives a little (measured 0.32 mm down the slope in 4 s): bound 1 mm.
  const RobotFacts robot = diffbot();
  const double expected = robot.mass_kg * kGravity * std::sin(0.2) * robot.wheel_radius_m / 2.0;
  const CliRun held = run("held", kDrive, "--set ground.slope_rad=0.2 --set 'controller.schedule=[[0,0,0]]'");
  ASSERT_EQ(held.cli.exit_code, 0) << held.cli.output;
  EXPECT_LT(std::abs(json_number(held.metrics, "final_x_m")), 1e-3);
  EXPECT_LT(std::abs(json_number(held.metrics, "final_y_m")), 1e-3);
  EXPECT_NEAR(held.log.mean("tau_l", 1.0, 4.0), expected, 1e-4);
  EXPECT_NEAR(held.log.mean("tau_r", 1.0, 4.0), expected, 1e-4);
}

TEST(GroundSlope, WithTooLittleMotorTorqueTheRobotRollsDownAtTheNetForceOverItsEffectiveMass) {
  // Torque limit 0.1 N m < 0.1725 N m: the motors brake at their limit and the robot rolls down.
  // Along the slope m x'' = m g sin(a) - 2 F, each wheel I x'' / r = F r - tau, so
  //   x'' = (m g sin(a) - 2 tau / r) / (m + 2 I / r^2)
  //       = (2.95 * 9.81 * 0.19867 - 2 * 0.1 / 0.06) / (2.95 + 2 * 0.00036 / 0.0036) = 0.767 m/s^2.
  // From rest, planar x(t) = -x'' t^2 / 2 cos(a). 1 % tolerance: the caster slides without
  // friction and nothing else is in the sum.
  const RobotFacts robot = diffbot();
  const double a = 0.2, tau = 0.1, r = robot.wheel_radius_m;
  const double accel = (robot.mass_kg * kGravity * std::sin(a) - 2.0 * tau / r) /
                       (robot.mass_kg + 2.0 * robot.wheel_inertia_kgm2 / (r * r));
  const CliRun rolls =
      run("rolls", kDrive,
          "--set ground.slope_rad=0.2 --set 'controller.schedule=[[0,0,0]]' --set motor.max_torque_Nm=0.1");
  ASSERT_EQ(rolls.cli.exit_code, 0) << rolls.cli.output;
  const auto& t = rolls.log.column.at("t");
  const auto& x = rolls.log.column.at("x");
  const double measured = -2.0 * x.back() / (t.back() * t.back() * std::cos(a));
  EXPECT_NEAR(measured, accel, 0.01 * accel);
  EXPECT_NEAR(rolls.log.mean("tau_l", 0.5, 4.0), tau, 1e-9);  // at the limit all the way
}

TEST(GroundSlope, TheRobotStartsOnTheTiltedSurfaceAtItsInitialPlanarPoseWithoutABounce) {
  // Uphill towards 0.7 rad, the robot at (0.5, -0.3) heading 2.0 rad, not aligned with the slope.
  const CliRun r = run("start", kDrive,
                       "--set ground.slope_rad=0.3 --set ground.uphill_heading_rad=0.7 --set initial_pose.x=0.5 "
                       "--set initial_pose.y=-0.3 --set initial_pose.theta=2.0 --set 'controller.schedule=[[0,0,0]]' "
                       "--set duration_s=1");
  ASSERT_EQ(r.cli.exit_code, 0) << r.cli.output;
  EXPECT_NEAR(r.log.column.at("x")[0], 0.5, 1e-12);
  EXPECT_NEAR(r.log.column.at("y")[0], -0.3, 1e-12);
  EXPECT_NEAR(r.log.column.at("theta")[0], 2.0, 1e-12);
  // Placed at its resting height: no drop, no bounce, no tilt over the first second (0.1 mm and
  // 1 mrad: a fall of a few mm or a rock on the caster would be far above).
  EXPECT_LT(json_number(r.metrics, "chassis_rise_max_m"), 1e-4);
  EXPECT_GT(json_number(r.metrics, "chassis_rise_min_m"), -1e-4);
  EXPECT_LT(json_number(r.metrics, "chassis_pitch_max_rad"), 1e-3);
  EXPECT_LT(json_number(r.metrics, "chassis_roll_max_rad"), 1e-3);
}

// ---- boxes -------------------------------------------------------------------------------------

TEST(GroundBoxes, APlankOnThePathLiftsTheChassisByItsHeightAndDisturbsTheTracking) {
  // A 1 cm plank across the line: the wheels climb it (the root, the axle midpoint, rises 1 cm)
  // while the caster 0.28 m behind is still on the floor: pitch atan(0.01 / 0.28) = 0.0357 rad.
  const CliRun level = run("plank_level", kLine);
  const CliRun plank = run("plank", kLine, "--set 'ground.boxes=[{size_m: [0.3, 1.2, 0.01], position_m: [1.0, 0.0]}]'");
  ASSERT_EQ(level.cli.exit_code, 0) << level.cli.output;
  ASSERT_EQ(plank.cli.exit_code, 0) << plank.cli.output;
  EXPECT_NEAR(json_number(plank.metrics, "chassis_rise_max_m"), 0.01, 5e-4);
  EXPECT_NEAR(json_number(plank.metrics, "chassis_pitch_max_rad"), std::atan(0.01 / 0.28), 0.005);
  // The level floor has no chassis figures (its metrics.json is as it always was).
  EXPECT_TRUE(std::isnan(json_number(level.metrics, "chassis_rise_max_m")));
  // Crossing (3.5-8 s): level, Kanayama stays within 0.6 mm; the jolts of the plank's edges
  // push it out by millimetres (measured 4.3 mm), so more than 3x the level's is the plank.
  const double level_error = json_number(level.metrics, "max_error_norm_m");
  EXPECT_LT(level_error, 1e-3);
  EXPECT_GT(json_number(plank.metrics, "max_error_norm_m"), 3.0 * level_error);
  // And it gets over: it ends at the line's end (2 m) like the level run, within 1 mm.
  EXPECT_NEAR(json_number(plank.metrics, "final_x_m"), 2.0, 1e-3);
}

TEST(GroundBoxes, ABoxTallerThanTheChassisClearanceIsAWall) {
  // 8 cm tall, its near face at x = 0.85 m: the chassis' front (0.10 m ahead of the axle, its
  // underside 4 cm up) meets it with the axle at 0.75 m, and the robot stays there while the
  // reference goes on to 2 m.
  const CliRun wall = run("wall", kLine, "--set 'ground.boxes=[{size_m: [0.3, 1.2, 0.08], position_m: [1.0, 0.0]}]'");
  ASSERT_EQ(wall.cli.exit_code, 0) << wall.cli.output;
  EXPECT_NEAR(json_number(wall.metrics, "final_x_m"), 0.85 - 0.10, 2e-3);
  EXPECT_GT(json_number(wall.metrics, "run_max_error_norm_m"), 1.2);  // the reference at 2 m, the robot at 0.75 m
  EXPECT_LT(json_number(wall.metrics, "chassis_rise_max_m"), 1e-3);  // pushed against, not climbed
}

TEST(GroundBoxes, APerBoxFrictionReplacesTheGroundsOnTheBox) {
  // A long 1 cm plank under the whole run: with friction 0 on the plank the robot that starts
  // on the floor and has to climb onto it cannot (its wheels spin against the edge), with the
  // ground's (1) it can.
  const std::string plank = "[{size_m: [2.0, 1.2, 0.01], position_m: [1.85, 0.0], friction: ";
  const CliRun grip = run("grip", kLine, "--set 'ground.boxes=" + plank + "1.0}]'");
  const CliRun slick = run("slick", kLine, "--set 'ground.boxes=" + plank + "0.0}]'");
  ASSERT_EQ(grip.cli.exit_code, 0) << grip.cli.output;
  ASSERT_EQ(slick.cli.exit_code, 0) << slick.cli.output;
  EXPECT_NEAR(json_number(grip.metrics, "final_x_m"), 2.0, 1e-2);
  EXPECT_LT(json_number(slick.metrics, "final_x_m"), 1.0);
}

// ---- determinism -------------------------------------------------------------------------------

TEST(GroundRuns, TheSameSlopeAndBoxesGiveByteIdenticalLogsAndTheResolvedScenarioRepeatsThem) {
  const std::string sets =
      "--set ground.slope_rad=0.1 --set ground.uphill_heading_rad=0.4 --set duration_s=6 "
      "--set 'ground.boxes=[{size_m: [0.3, 1.2, 0.01], position_m: [1.0, 0.0], yaw_rad: 0.2}]'";
  const CliRun a = run("repeat_a", kLine, sets);
  const CliRun b = run("repeat_b", kLine, sets);
  ASSERT_EQ(a.cli.exit_code, 0) << a.cli.output;
  ASSERT_EQ(b.cli.exit_code, 0) << b.cli.output;
  EXPECT_EQ(read_text(a.dir / "trajectory.csv"), read_text(b.dir / "trajectory.csv"));
  const fs::path again = fresh_dir("ground_repeat_resolved");
  const auto r = run_cli("run " + (a.dir / "scenario.resolved.yaml").string() + " --quiet --out " + again.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_text(a.dir / "trajectory.csv"), read_text(again / "trajectory.csv"));
  EXPECT_NE(read_text(a.dir / "scenario.resolved.yaml").find("yaw_rad: 0.2"), std::string::npos);
}

// ---- bad input ---------------------------------------------------------------------------------

struct Refusal {
  std::string file;
  testing::CliResult result;
  bool wrote = false;
};

Refusal refuse(const std::string& test, const std::string& ground_block, const std::string& extra = "") {
  const fs::path dir = fresh_dir("ground_bad_" + test);
  const std::string file = write_text(dir / "s.yaml", "duration_s: 1\n" + extra + ground_block);
  const fs::path out = dir / "out";
  Refusal r{file, run_cli("run " + file + " --quiet --out " + out.string())};
  r.wrote = fs::exists(out);
  return r;
}

TEST(GroundBadInput, EachBadKeyIsOneLineNamingFileLineAndKeyWithExitCodeTwoAndNothingWritten) {
  struct Case {
    std::string name, block, extra, starts;  // `starts`: the message after "FILE:"
  };
  const std::vector<Case> cases = {
      {"steep", "ground:\n  slope_rad: 0.4\n", "",
       "3: ground.slope_rad: expected a number (in [-0.35, 0.35]), got 0.4"},
      {"nan_slope", "ground:\n  slope_rad: .nan\n", "", "3: ground.slope_rad: expected a number"},
      {"negative_size", "ground:\n  boxes:\n    - {size_m: [0.3, -0.1, 0.01], position_m: [1, 0]}\n", "",
       "4: ground.boxes[0].size_m: expected a list of numbers (3 numbers, each in (0, 100]), got [0.3, -0.1, 0.01]"},
      {"zero_size",
       "ground:\n  boxes:\n    - {size_m: [0.3, 1, 0.01], position_m: [2, 0]}\n    - {size_m: [0, 1, 1], position_m: "
       "[3, 0]}\n",
       "", "5: ground.boxes[1].size_m: expected a list of numbers (3 numbers, each in (0, 100]), got [0, 1, 1]"},
      {"nan_position", "ground:\n  boxes:\n    - {size_m: [0.3, 1, 0.01], position_m: [.nan, 0]}\n", "",
       "4: ground.boxes[0].position_m: expected a list of numbers (2 numbers, each in [-10000, 10000]), got [nan, 0]"},
      {"missing_size", "ground:\n  boxes:\n    - {position_m: [1, 0]}\n", "",
       "4: ground.boxes[0].size_m: required key is missing"},
      {"unknown_key", "ground:\n  boxes:\n    - {size_m: [1, 1, 1], position_m: [3, 0], colour: red}\n", "",
       "4: ground.boxes[0].colour: unknown key (known: size_m, position_m, yaw_rad, friction)"},
      {"not_a_list", "ground:\n  boxes: 3\n", "",
       "3: ground.boxes: expected a list of mappings {size_m, position_m, yaw_rad, friction}, got '3'"},
      {"not_a_mapping", "ground:\n  boxes:\n    - [1, 1, 1]\n", "", "4: ground.boxes[0]: expected a mapping"},
      {"string_size", "ground:\n  boxes:\n    - {size_m: big, position_m: [3, 0]}\n", "",
       "4: ground.boxes[0].size_m: expected a list of numbers (3 numbers, each in (0, 100]), got 'big'"},
      {"unknown_ground_key", "ground:\n  tilt: 0.1\n", "",
       "3: ground.tilt: unknown key (known: boxes, slope_rad, uphill_heading_rad)"},
      // The robot's chassis reaches 0.10 m ahead of the axle: a box from x = 0.05 m is inside it.
      {"overlap", "ground:\n  boxes:\n    - {size_m: [0.3, 0.3, 0.05], position_m: [0.2, 0.0]}\n", "",
       "4: ground.boxes[0]: overlaps the robot at initial_pose (x 0, y 0, theta 0)"},
      {"overlap_turned", "ground:\n  boxes:\n    - {size_m: [0.3, 0.3, 0.05], position_m: [0.0, 0.2]}\n",
       "initial_pose: {x: 0, y: 0, theta: 1.5707963267948966}\n",
       "5: ground.boxes[0]: overlaps the robot at initial_pose"},
      {"kinematic", "ground:\n  slope_rad: 0.1\n", "plant: {model: kinematic}\n",
       "4: ground.slope_rad: plant.model is kinematic, which has no ground contact"},
      {"real_robot", "ground:\n  boxes:\n    - {size_m: [1, 1, 1], position_m: [3, 0]}\n",
       "hil: {mode: plant_on_board}\n",
       "5: ground.boxes: hil.mode is plant_on_board: the ground is the real robot's floor"},
  };
  for (const auto& c : cases) {
    const Refusal r = refuse(c.name, c.block, c.extra);
    EXPECT_EQ(r.result.exit_code, 2) << c.name << ": " << r.result.output;
    EXPECT_EQ(r.result.output.rfind(r.file + ":" + c.starts, 0), 0u) << c.name << ": " << r.result.output;
    EXPECT_EQ(std::count(r.result.output.begin(), r.result.output.end(), '\n'), 1) << c.name << ": " << r.result.output;
    EXPECT_FALSE(r.wrote) << c.name;
  }
  // Just clear of the chassis (its front at 0.10 m, the box from 0.105 m) is accepted.
  const Refusal clear =
      refuse("clear", "ground:\n  boxes:\n    - {size_m: [0.3, 0.3, 0.05], position_m: [0.255, 0.0]}\n");
  EXPECT_EQ(clear.result.exit_code, 0) << clear.result.output;
}

TEST(GroundBadInput, ABadBoxGivenWithSetNamesTheSetArgument) {
  const fs::path dir = fresh_dir("ground_bad_set");
  const std::string file = write_text(dir / "s.yaml", "duration_s: 1\n");
  const auto r = run_cli("run " + file + " --quiet --out " + (dir / "out").string() +
                         " --set 'ground.boxes=[{size_m: [1, 1], position_m: [3, 0]}]'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output.rfind("--set ground.boxes=[{size_m: [1, 1], position_m: [3, 0]}]: ground.boxes[0].size_m: "
                           "expected a list of numbers (3 numbers, each in (0, 100]), got 2 numbers",
                           0),
            0u)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
}  // namespace trackbench
