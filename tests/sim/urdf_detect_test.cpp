// Any diff-drive URDF (issue 11, item 2): the wheel joints and the caster found in the URDF when
// the scenario does not name them, the geometry read from it, and what was found noted in
// scenario.resolved.yaml. The robot is made here, a small one of other proportions than
// models/diffbot.urdf, with joint and link names of another convention.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "cli_helpers.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::json_number;
using testing::read_text;
using testing::run_cli;
using testing::write_text;

using trackbench::testing::kScenarios;

std::string wheel_link(const std::string& name) {
  // A 50 g disc of radius 0.033 m, 0.018 m wide: I_axle = m r^2 / 2, the others m (3 r^2 + w^2) / 12.
  return "  <link name=\"" + name + "\">\n"
         "    <inertial><mass value=\"0.05\"/>"
         "<inertia ixx=\"1.4963e-5\" ixy=\"0\" ixz=\"0\" iyy=\"2.7225e-5\" iyz=\"0\" izz=\"1.4963e-5\"/></inertial>\n"
         "    <collision><origin xyz=\"0 0 0\" rpy=\"1.5707963267948966 0 0\"/>"
         "<geometry><cylinder radius=\"0.033\" length=\"0.018\"/></geometry></collision>\n"
         "  </link>\n";
}

std::string wheel_joint(const std::string& name, const std::string& child, double y) {
  return "  <joint name=\"" + name + "\" type=\"continuous\"><parent link=\"base_footprint_link\"/><child link=\"" +
         child + "\"/><origin xyz=\"0 " + std::to_string(y) + " 0\"/><axis xyz=\"0 1 0\"/></joint>\n";
}

std::string caster(const std::string& name, double x) {
  return "  <link name=\"" + name + "\">\n"
         "    <inertial><mass value=\"0.01\"/>"
         "<inertia ixx=\"4e-7\" ixy=\"0\" ixz=\"0\" iyy=\"4e-7\" iyz=\"0\" izz=\"4e-7\"/></inertial>\n"
         "    <collision><geometry><sphere radius=\"0.01\"/></geometry></collision>\n"
         "  </link>\n"
         "  <joint name=\"" + name + "_joint\" type=\"fixed\"><parent link=\"base_footprint_link\"/><child link=\"" +
         name + "\"/><origin xyz=\"" + std::to_string(x) + " 0 -0.023\"/></joint>\n";
}

// A 1 kg deck 0.16 x 0.14 x 0.04 m, wheels of radius 0.033 m at y = +-0.08 m, one ball caster
// (or as many as `casters` says) 0.11 m behind the axle; `extra` goes inside <robot>.
std::string small_robot(int casters = 1, const std::string& extra = "") {
  std::string urdf =
      "<?xml version=\"1.0\"?>\n<robot name=\"small\">\n"
      "  <link name=\"base_footprint_link\">\n"
      "    <inertial><origin xyz=\"-0.03 0 0.01\"/><mass value=\"1.0\"/>"
      "<inertia ixx=\"0.001767\" ixy=\"0\" ixz=\"0\" iyy=\"0.002267\" iyz=\"0\" izz=\"0.004267\"/></inertial>\n"
      "    <collision><origin xyz=\"-0.03 0 0.01\"/><geometry><box size=\"0.16 0.14 0.04\"/></geometry></collision>\n"
      "  </link>\n" +
      wheel_link("wheel_left_link") + wheel_link("wheel_right_link") +
      wheel_joint("wheel_left_joint", "wheel_left_link", 0.08) + wheel_joint("wheel_right_joint", "wheel_right_link", -0.08);
  const char* names[] = {"caster_back_link", "caster_front_link", "caster_2_link"};
  const double xs[] = {-0.11, 0.05, -0.05};
  for (int i = 0; i < casters; ++i) urdf += caster(names[i], xs[i]);
  return urdf + extra + "</robot>\n";
}

TEST(UrdfDetect, ASmallRobotOfOtherNamesTracksTheFigureEightWithNoKeyDescribingIt) {
  const auto dir = fresh_dir("urdf_detect_small");
  const std::string urdf = write_text(dir / "small.urdf", small_robot());
  const auto r = run_cli("run " + kScenarios + "figure_eight.yaml --entry kanayama --quiet --set robot.urdf=" + urdf +
                         " --set metrics.window_start_s=10 --out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string resolved = read_text(dir / "out" / "scenario.resolved.yaml");
  EXPECT_NE(resolved.find("  left_wheel_joint: \"wheel_left_joint\"  # found in the URDF\n"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("  right_wheel_joint: \"wheel_right_joint\"  # found in the URDF\n"), std::string::npos);
  EXPECT_NE(resolved.find("  caster_links: [\"caster_back_link\"]  # found in the URDF: caster_back_link (ball)\n"),
            std::string::npos) << resolved;
  EXPECT_NE(resolved.find("  axle_midpoint: [0, 0]  # found in the URDF: the midpoint of the wheel joints\n"),
            std::string::npos) << resolved;
  EXPECT_NE(resolved.find("  nominal_wheel_radius_m: 0.033  # from the URDF\n"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("  nominal_track_m: 0.16  # from the URDF\n"), std::string::npos) << resolved;
  // After the 0.1 m start offset is taken up (10 s), Kanayama holds the 2 m by 1 m figure eight
  // within 1 cm with this robot's r = 0.033 m and b = 0.08 m, read from its URDF (measured 2.4 mm).
  const std::string metrics = read_text(dir / "out" / "metrics.json");
  EXPECT_LT(json_number(metrics, "max_cross_track_m"), 0.01) << metrics;
  EXPECT_LT(json_number(metrics, "max_error_norm_m"), 0.02) << metrics;
}

TEST(UrdfDetect, NoneOrThreeWheelCandidatesOrThreeCastersAreOneLineErrorsThatSayWhatToSet) {
  const auto dir = fresh_dir("urdf_detect_bad");
  const std::string scenario = write_text(dir / "s.yaml", "duration_s: 0.1\nrobot:\n  urdf: robot.urdf\n");
  write_text(dir / "robot.urdf", small_robot());
  const auto run = [&](const std::string& urdf) {
    write_text(dir / "robot.urdf", urdf);
    return run_cli("run " + scenario + " --quiet --out " + (dir / "out").string());
  };
  const std::string hint =
      " (a wheel: a continuous or revolute joint from the root link about its y axis, to a link with a cylinder or "
      "sphere collision); name them with robot.left_wheel_joint and robot.right_wheel_joint (and a skid steer's others with robot.left_coupled_joints and robot.right_coupled_joints)\n";
  // The line of the robot: section's mapping (there is no key to point at).
  const std::string prefix = scenario + ":3: robot.left_wheel_joint: " + fs::canonical(dir / "robot.urdf").string() + ": ";

  std::string no_wheels = small_robot();
  for (const char* j : {"wheel_left_joint", "wheel_right_joint"}) {
    const std::string from = std::string("<joint name=\"") + j + "\" type=\"continuous\"";
    no_wheels.replace(no_wheels.find(from), from.size(), std::string("<joint name=\"") + j + "\" type=\"fixed\"");
  }
  auto r = run(no_wheels);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, prefix + "cannot tell the wheels: no joint looks like one" + hint);

  r = run(small_robot(1, wheel_link("wheel_middle_link") + wheel_joint("wheel_middle_joint", "wheel_middle_link", 0.0)));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, prefix + "cannot tell the wheels: 3 joints look like one: 'wheel_left_joint', 'wheel_middle_joint', "
                               "'wheel_right_joint'" + hint);

  r = run(small_robot(3));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, scenario + ":3: robot.caster_links: " + fs::canonical(dir / "robot.urdf").string() +
                          ": cannot tell the casters: 3 links look like one (a sphere collision, or a wheel on a "
                          "vertical swivel): 'caster_2_link', 'caster_back_link', 'caster_front_link'; name them "
                          "with robot.caster_links ([] for none)\n");
  EXPECT_FALSE(fs::exists(dir / "out"));

  // Naming them is the way out: the keys win over the search.
  write_text(dir / "named.yaml",
             "duration_s: 0.1\nrobot:\n  urdf: robot.urdf\n  left_wheel_joint: wheel_left_joint\n"
             "  right_wheel_joint: wheel_right_joint\n  caster_links: [caster_front_link]\n");
  write_text(dir / "robot.urdf", small_robot(3, wheel_link("wheel_middle_link") +
                                                   wheel_joint("wheel_middle_joint", "wheel_middle_link", 0.0)));
  r = run_cli("run " + (dir / "named.yaml").string() + " --quiet --out " + (dir / "named").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(read_text(dir / "named" / "scenario.resolved.yaml")
                .find("  caster_links: [\"caster_front_link\"]  # from the scenario: caster_front_link (ball)\n"),
            std::string::npos);

  // A named caster that is a wheel, or no link at all, is refused with the key's line.
  r = run_cli("run " + (dir / "named.yaml").string() + " --quiet --set robot.caster_links=[wheel_left_link] --out " +
              (dir / "bad").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "--set robot.caster_links=[wheel_left_link]: robot.caster_links: " +
                          fs::canonical(dir / "robot.urdf").string() +
                          ":7: link 'wheel_left_link' is a driven wheel, not a caster\n");
  r = run_cli("run " + (dir / "named.yaml").string() + " --quiet --set robot.caster_links=[a,a] --out " +
              (dir / "bad").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "--set robot.caster_links=[a,a]: robot.caster_links: expected a list of names (at most 2 "
                      "distinct names), got 'a' twice\n");
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

// The columns t, x, y of trajectory.csv.
std::vector<std::array<double, 3>> read_txy(const fs::path& csv) {
  const testing::CsvColumns c = testing::csv_columns(read_text(csv));
  std::vector<std::array<double, 3>> rows;
  for (std::size_t i = 0; i < c.at("t").size(); ++i) rows.push_back({c.at("t")[i], c.at("x")[i], c.at("y")[i]});
  return rows;
}

// A robot whose root frame is not on the axle (here 0.06 m behind it, as with a root at the
// chassis centre): the pose is the axle midpoint's, found from the wheel joints, so a spin in place
// stays put. Taking the root frame's pose would draw a circle of 0.06 m radius.
TEST(UrdfDetect, ThePoseIsTheAxleMidpointsWhereverTheRootFrameIs) {
  const auto dir = fresh_dir("urdf_detect_axle");
  std::string urdf = small_robot();
  for (const char* y : {"0.080000", "-0.080000"}) {
    const std::string from = std::string("<origin xyz=\"0 ") + y + " 0\"/>";
    urdf.replace(urdf.find(from), from.size(), std::string("<origin xyz=\"0.06 ") + y + " 0\"/>");
  }
  const std::string path = write_text(dir / "offset.urdf", urdf);
  const auto r = run_cli("run " + kScenarios + "open_loop_spin.yaml --quiet --set duration_s=4 --set robot.urdf=" +
                         path + " --out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(read_text(dir / "out" / "scenario.resolved.yaml")
                .find("  axle_midpoint: [0.06, 0]  # found in the URDF: the midpoint of the wheel joints\n"),
            std::string::npos);
  double max_drift = 0.0;
  for (const auto& [t, x, y] : read_txy(dir / "out" / "trajectory.csv")) max_drift = std::max(max_drift, std::hypot(x, y));
  // diffbot's bound (physics_kinematics_test); measured 5.5 mm, the chassis' centre of mass being
  // 0.09 m behind the axle. The root frame's would be 0.12 m.
  EXPECT_LT(max_drift, 0.01);

  // Telling it the root frame is the tracked point brings the circle back: the key is applied.
  const auto at_root = run_cli("run " + kScenarios + "open_loop_spin.yaml --quiet --set duration_s=4 --set robot.urdf=" +
                               path + " --set robot.axle_midpoint=[0,0] --out " + (dir / "root").string());
  ASSERT_EQ(at_root.exit_code, 0) << at_root.output;
  double max_radius = 0.0;
  for (const auto& [t, x, y] : read_txy(dir / "root" / "trajectory.csv")) max_radius = std::max(max_radius, std::hypot(x, y));
  EXPECT_NEAR(max_radius, 0.12, 0.01);  // the root frame circles the axle at 0.06 m: a diameter of 0.12 m away
}

// The ground's check that no box starts inside the robot places the robot's footprint about the
// axle midpoint too: with the root 0.06 m behind the axle, the chassis and caster span x in [-0.18, -0.01]
// and the wheels reach 0.033 m forward of the axle.
TEST(UrdfDetect, TheBoxOverlapCheckPlacesTheRobotAtItsAxleMidpoint) {
  const auto dir = fresh_dir("urdf_detect_axle_boxes");
  std::string urdf = small_robot();
  for (const char* y : {"0.080000", "-0.080000"}) {
    const std::string from = std::string("<origin xyz=\"0 ") + y + " 0\"/>";
    urdf.replace(urdf.find(from), from.size(), std::string("<origin xyz=\"0.06 ") + y + " 0\"/>");
  }
  const std::string path = write_text(dir / "offset.urdf", urdf);
  const auto run = [&](double box_x) {
    const std::string box = "[{size_m: [0.02, 0.4, 0.01], position_m: [" + std::to_string(box_x) + ", 0]}]";
    return run_cli("run " + kScenarios + "open_loop_straight.yaml --quiet --set duration_s=0.1 --set robot.urdf=" + path +
                   " --set 'ground.boxes=" + box + "' --out " + (dir / "out").string());
  };
  EXPECT_EQ(run(0.05).exit_code, 0);  // just ahead of the wheels: clear (in the root frame it was inside)
  const auto inside = run(-0.16);     // under the chassis' rear: refused (in the root frame it was behind)
  EXPECT_EQ(inside.exit_code, 2);
  EXPECT_NE(inside.output.find("ground.boxes[0]: overlaps the robot at initial_pose"), std::string::npos) << inside.output;
  EXPECT_NE(inside.output.find("whose footprint reaches from -0.180 to 0.033 m along its x"), std::string::npos)
      << inside.output;
}

// A swivel caster (a wheel on a horizontal joint, trailing below a vertical one) is found by its
// joints and rolls with the wheels' friction: in a spin in place the swivel turns across the path
// and the caster rolls, so the wheels need almost no torque once at speed. The same caster welded
// straight (a fixed swivel) skids sideways with friction mu N at 0.13 m from the axle, and the
// wheels must push it round: the test tells a swivel that swivels from one that does not.
std::string swivel_caster(const std::string& swivel_type) {
  return "  <link name=\"caster_fork_link\">\n"
         "    <inertial><mass value=\"0.01\"/>"
         "<inertia ixx=\"1e-6\" ixy=\"0\" ixz=\"0\" iyy=\"1e-6\" iyz=\"0\" izz=\"1e-6\"/></inertial>\n"
         "  </link>\n"
         "  <joint name=\"caster_swivel_joint\" type=\"" + swivel_type + "\"><parent link=\"base_footprint_link\"/>"
         "<child link=\"caster_fork_link\"/><origin xyz=\"-0.11 0 -0.005\"/><axis xyz=\"0 0 1\"/></joint>\n"
         "  <link name=\"caster_wheel_link\">\n"
         "    <inertial><mass value=\"0.01\"/>"
         "<inertia ixx=\"1e-6\" ixy=\"0\" ixz=\"0\" iyy=\"1e-6\" iyz=\"0\" izz=\"1e-6\"/></inertial>\n"
         "    <collision><origin rpy=\"1.5707963267948966 0 0\"/>"
         "<geometry><cylinder radius=\"0.028\" length=\"0.01\"/></geometry></collision>\n"
         "  </link>\n"
         "  <joint name=\"caster_wheel_joint\" type=\"continuous\"><parent link=\"caster_fork_link\"/>"
         "<child link=\"caster_wheel_link\"/><origin xyz=\"-0.02 0 0\"/><axis xyz=\"0 1 0\"/></joint>\n";
}

TEST(UrdfDetect, ASwivelCasterIsFoundByItsJointsAndSwivels) {
  const auto dir = fresh_dir("urdf_detect_swivel");
  struct Spin {
    double max_drift_m = 0.0, mean_abs_torque_Nm = 0.0;
  };
  const auto spin = [&](const std::string& name, const std::string& swivel_type) {
    const std::string path = write_text(dir / (name + ".urdf"), small_robot(0, swivel_caster(swivel_type)));
    const auto r = run_cli("run " + kScenarios + "open_loop_spin.yaml --quiet --set duration_s=6 --set robot.urdf=" +
                           path + " --out " + (dir / name).string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    Spin s;
    for (const auto& [t, x, y] : read_txy(dir / name / "trajectory.csv")) s.max_drift_m = std::max(s.max_drift_m, std::hypot(x, y));
    // The wheel torques over the last 2 s, at speed.
    const testing::CsvColumns c = testing::csv_columns(read_text(dir / name / "trajectory.csv"));
    int n = 0;
    for (std::size_t i = 0; i < c.at("t").size(); ++i) {
      if (c.at("t")[i] < 4.0) continue;
      s.mean_abs_torque_Nm += std::abs(c.at("tau_l")[i]) + std::abs(c.at("tau_r")[i]);
      n += 2;
    }
    s.mean_abs_torque_Nm /= n;
    return s;
  };
  const Spin swivelling = spin("swivel", "continuous");
  EXPECT_NE(read_text(dir / "swivel" / "scenario.resolved.yaml")
                .find("  caster_links: [\"caster_wheel_link\"]  # found in the URDF: caster_wheel_link (swivel)\n"),
            std::string::npos);
  EXPECT_LT(swivelling.max_drift_m, 0.01);  // diffbot's bound (physics_kinematics_test)
  // Measured 0.002 N m swivelling and 0.033 N m welded (about mu N 0.13 m shared by the wheels).
  EXPECT_LT(swivelling.mean_abs_torque_Nm, 0.01);
  const Spin welded = spin("welded", "fixed");
  EXPECT_GT(welded.mean_abs_torque_Nm, 0.02);
}

// Two ball casters (front and back, as on many small robots) are both found, and the robot drives
// straight as the kinematics say.
TEST(UrdfDetect, TwoBallCastersAreBothFoundAndTheRobotDrivesStraight) {
  const auto dir = fresh_dir("urdf_detect_two_casters");
  const std::string path = write_text(dir / "two.urdf", small_robot(2));
  const auto r = run_cli("run " + kScenarios + "open_loop_straight.yaml --quiet --set duration_s=4 --set robot.urdf=" +
                         path + " --out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(read_text(dir / "out" / "scenario.resolved.yaml")
                .find("  caster_links: [\"caster_back_link\", \"caster_front_link\"]  # found in the URDF: "
                      "caster_back_link (ball), caster_front_link (ball)\n"),
            std::string::npos);
  const auto rows = read_txy(dir / "out" / "trajectory.csv");
  // 5 rad/s on wheels of 0.033 m for 4 s, less the motor's start (about 0.45 s of lag at full
  // speed): the last row's x within 1 % of r w (t - lag) is what diffbot achieves; here the
  // reference is the same run's straightness: no lateral drift beyond 1 cm.
  EXPECT_LT(std::abs(rows.back()[2]), 0.01);
  EXPECT_GT(rows.back()[1], 0.5);
}

// A controller given another wheel radius than the URDF's (robot.nominal_wheel_radius_m) is
// warned about once, and the run shows it applied: the wheel-speed commands are computed with the
// nominal radius, so the robot covers r_urdf / r_nominal of the commanded distance.
TEST(UrdfDetect, ANominalGeometryOtherThanTheUrdfsIsWarnedAboutAndApplied) {
  const auto dir = fresh_dir("urdf_detect_nominal");
  const std::string scenario = write_text(dir / "s.yaml",
                                          "duration_s: 4\n"
                                          "robot:\n  nominal_wheel_radius_m: 0.063\n"
                                          "reference:\n  type: line\n  speed_mps: 0.2\n"
                                          "controller:\n  name: open_loop\n  mode: twist\n  schedule: [[0, 0.2, 0]]\n");
  const auto run = [&](const std::string& name, const std::string& sets) {
    return run_cli("run " + scenario + " --quiet " + sets + " --out " + (dir / name).string());
  };
  auto r = run("nominal", "");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "trackbench: warning: " + scenario +
                          ":3: robot.nominal_wheel_radius_m: 0.063 m differs from the URDF's 0.06 m by 5 %: the "
                          "controllers are given the scenario's, the physics uses the URDF's (set "
                          "robot.nominal_mismatch_intended: true if that is meant)\n");
  EXPECT_EQ(read_text(dir / "nominal" / "scenario.resolved.yaml").rfind("# warning: " + scenario + ":3: ", 0), 0u);
  auto flat = run("urdf", "--set robot.nominal_wheel_radius_m=0.06");
  ASSERT_EQ(flat.exit_code, 0) << flat.output;
  EXPECT_EQ(flat.output, "");
  const double x_nominal = read_txy(dir / "nominal" / "trajectory.csv").back()[1];
  const double x_urdf = read_txy(dir / "urdf" / "trajectory.csv").back()[1];
  EXPECT_NEAR(x_nominal / x_urdf, 0.06 / 0.063, 0.002);

  r = run("intended", "--set robot.nominal_mismatch_intended=true");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "");
}

}  // namespace
}  // namespace trackbench
