// Any diff-drive URDF (issue 11, item 2): the wheel joints and the caster found in the URDF when
// the scenario does not name them, the geometry read from it, and what was found noted in
// scenario.resolved.yaml. The robot is made here, a small one of other proportions than
// models/diffbot.urdf, with joint and link names of another convention.
#include <gtest/gtest.h>

#include <string>

#include "cli_helpers.h"

namespace trackbench {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::json_number;
using testing::read_text;
using testing::run_cli;
using testing::write_text;

const std::string kScenarios = std::string(TRACKBENCH_SOURCE_DIR) + "/scenarios/";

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
  for (int i = 0; i < casters; ++i) urdf += caster(i == 0 ? "caster_back_link" : "caster_front_link", i == 0 ? -0.11 : 0.05);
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
  EXPECT_NE(resolved.find("  caster_link: \"caster_back_link\"  # found in the URDF\n"), std::string::npos);
  // After the 0.1 m start offset is taken up (10 s), Kanayama holds the 2 m by 1 m figure eight
  // within 1 cm with this robot's r = 0.033 m and b = 0.08 m, read from its URDF (measured 2.4 mm).
  const std::string metrics = read_text(dir / "out" / "metrics.json");
  EXPECT_LT(json_number(metrics, "window_max_cross_track_m"), 0.01) << metrics;
  EXPECT_LT(json_number(metrics, "window_max_error_norm_m"), 0.02) << metrics;
}

TEST(UrdfDetect, NoneOrThreeWheelCandidatesOrTwoCastersAreOneLineErrorsThatSayWhatToSet) {
  const auto dir = fresh_dir("urdf_detect_bad");
  const std::string scenario = write_text(dir / "s.yaml", "duration_s: 0.1\nrobot:\n  urdf: robot.urdf\n");
  write_text(dir / "robot.urdf", small_robot());
  const auto run = [&](const std::string& urdf) {
    write_text(dir / "robot.urdf", urdf);
    return run_cli("run " + scenario + " --quiet --out " + (dir / "out").string());
  };
  const std::string hint =
      " (a wheel: a continuous or revolute joint from the root link about its y axis, to a link with a cylinder or "
      "sphere collision); name them with robot.left_wheel_joint and robot.right_wheel_joint\n";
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

  r = run(small_robot(2));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, scenario + ":3: robot.caster_link: " + fs::canonical(dir / "robot.urdf").string() +
                          ": cannot tell the caster: 2 links have a sphere collision: 'caster_back_link', "
                          "'caster_front_link'; name the one with robot.caster_link ('none' for no caster)\n");
  EXPECT_FALSE(fs::exists(dir / "out"));

  // Naming them is the way out: the keys win over the search.
  write_text(dir / "named.yaml",
             "duration_s: 0.1\nrobot:\n  urdf: robot.urdf\n  left_wheel_joint: wheel_left_joint\n"
             "  right_wheel_joint: wheel_right_joint\n  caster_link: caster_front_link\n");
  write_text(dir / "robot.urdf", small_robot(2, wheel_link("wheel_middle_link") +
                                                   wheel_joint("wheel_middle_joint", "wheel_middle_link", 0.0)));
  r = run_cli("run " + (dir / "named.yaml").string() + " --quiet --out " + (dir / "named").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(read_text(dir / "named" / "scenario.resolved.yaml").find("  caster_link: \"caster_front_link\"\n"),
            std::string::npos);
}

}  // namespace
}  // namespace trackbench
