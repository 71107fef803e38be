#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "sim/robot_model.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

const std::string kDiffbot = trackbench::testing::source_dir() + "/models/diffbot.urdf";

std::string temp_urdf(const std::string& name, const std::string& xml) {
  const auto dir = std::filesystem::temp_directory_path() / "trackbench_urdf_tests";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << xml;
  return path.string();
}

std::string load_error(const std::string& path) {
  try {
    load_urdf(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

// A minimal valid robot: a base and one wheel, with the text of one element replaceable.
std::string robot_xml(const std::string& base_inertial, const std::string& wheel_geometry) {
  return R"(<?xml version="1.0"?>
<robot name="t">
  <link name="base_link">)" + base_inertial + R"(</link>
  <link name="wheel">
    <inertial><mass value="0.2"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
    <collision><geometry>)" + wheel_geometry + R"(</geometry></collision>
  </link>
  <joint name="wheel_joint" type="continuous">
    <parent link="base_link"/><child link="wheel"/><origin xyz="0 0.2 0"/><axis xyz="0 1 0"/>
  </joint>
</robot>)";
}
const std::string kGoodInertial =
    R"(<inertial><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>)";

TEST(UrdfLoader, LoadsThePaperRobotWithItsMassesRadiusAndTrack) {
  const RobotModel m = load_urdf(kDiffbot);
  EXPECT_EQ(m.name, "diffbot");
  ASSERT_EQ(m.links.size(), 4u);
  EXPECT_EQ(m.links[0].name, "base_link");
  // 2.5 (chassis) + 2 x 0.2 (wheels) + 0.05 (caster), as written in the URDF's <inertial>s.
  EXPECT_NEAR(m.total_mass_kg(), 2.95, 1e-12);
  EXPECT_NEAR(m.links[m.find_link("base_link")].inertia(2, 2), 0.077417, 1e-12);
  const WheelJoints w = find_wheels(m, "left_wheel_joint", "right_wheel_joint");
  EXPECT_NEAR(w.geometry.wheel_radius_m, 0.06, 1e-12);
  EXPECT_NEAR(w.geometry.half_track_m, 0.275, 1e-12);
  EXPECT_EQ(w.left_sign, 1.0);
  EXPECT_EQ(w.right_sign, 1.0);
}

TEST(UrdfLoader, RejectsAMissingFile) {
  EXPECT_EQ(load_error("/nonexistent/robot.urdf"), "/nonexistent/robot.urdf: no such file");
}

TEST(UrdfLoader, RejectsMalformedXmlNamingTheLine) {
  const auto path = temp_urdf("malformed.urdf", "<?xml version=\"1.0\"?>\n<robot name=\"x\">\n  <link name=\"a\">\n</robot>\n");
  const std::string err = load_error(path);
  EXPECT_EQ(err.rfind(path + ":", 0), 0u) << err;
  EXPECT_NE(err.find("malformed XML"), std::string::npos) << err;
}

TEST(UrdfLoader, RejectsALinkWithZeroMass) {
  const auto path = temp_urdf("zero_mass.urdf",
                              robot_xml(R"(<inertial><mass value="0"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>)",
                                        R"(<sphere radius="0.05"/>)"));
  // Line 3: the base link's <link> and <inertial> (robot_xml puts them on one line).
  EXPECT_EQ(load_error(path), path + ":3: link 'base_link': mass must be > 0, got '0'");
}

TEST(UrdfLoader, RejectsAMasslessRootThatNothingWithAMassIsFixedTo) {
  // A link without <inertial> is massless (and lumped into its parent when on a fixed joint,
  // tests/sim/published_robots_test.cpp); a massless root with only a wheel is no body.
  const auto path = temp_urdf("no_inertial.urdf", robot_xml("", R"(<sphere radius="0.05"/>)"));
  EXPECT_EQ(load_error(path), path + ":3: link 'base_link': no <inertial>, and no link with one is joined to it by a "
                                     "fixed joint: the robot's body needs a mass");
}

TEST(UrdfLoader, RejectsAnInertiaThatIsNotPositiveDefinite) {
  const auto path = temp_urdf("bad_inertia.urdf",
                              robot_xml(R"(<inertial><mass value="2"/><inertia ixx="-0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>)",
                                        R"(<sphere radius="0.05"/>)"));
  EXPECT_EQ(load_error(path), path + ":3: link 'base_link': inertia must be positive definite, got ixx=\"-0.1\" "
                                     "ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"");
}

TEST(UrdfLoader, RejectsAMeshFileThatIsNotThereNamingTheElementAndWhereItLooked) {
  // A plain file name is relative to the URDF's folder (tests/sim/urdf_mesh_test.cpp has the rest).
  const auto path = temp_urdf("mesh.urdf", robot_xml(kGoodInertial, R"(<mesh filename="no_such_wheel.stl"/>)"));
  const std::string dir = std::filesystem::path(path).parent_path().string();
  EXPECT_EQ(load_error(path), path + ":6: link 'wheel' collision 0: mesh 'no_such_wheel.stl': " + dir +
                                  "/no_such_wheel.stl: no such file");
}

TEST(UrdfLoader, RejectsAMissingWheelJointNamingIt) {
  const RobotModel m = load_urdf(kDiffbot);
  try {
    find_wheels(m, "left_wheel_joint", "rear_wheel_joint");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              kDiffbot + ": no joint named 'rear_wheel_joint' (robot.left_wheel_joint / robot.right_wheel_joint)");
  }
}

TEST(UrdfLoader, RejectsAnInvalidUrdfWithUrdfdomsReason) {
  // Valid XML, but a joint names a link that does not exist.
  const auto path = temp_urdf("bad_joint.urdf", R"(<robot name="t"><link name="a">)" + kGoodInertial +
                                                    R"(</link><joint name="j" type="fixed"><parent link="a"/><child link="ghost"/></joint></robot>)");
  const std::string err = load_error(path);
  // The line is the <joint>'s, which urdfdom's message names (all of this file is on line 1).
  EXPECT_EQ(err.rfind(path + ":1: not a valid URDF", 0), 0u) << err;
}

}  // namespace
}  // namespace trackbench
