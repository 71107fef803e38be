// SDF models (issue 21, item 4): a diff-drive model.sdf, what Gazebo users have, loads and drives
// as its URDF twin does, meshes through model:// as well. Every file is written here:
// - diffbot's twin in SDF 1.9's own conventions (the model frame on the ground, link poses
//   relative to the model or to a <frame>, one wheel axis expressed in the model frame, a revolute
//   joint without limits) and in SDF 1.6's (Gazebo classic: use_parent_model_frame) give the
//   RobotModel that load_urdf gives for models/diffbot.urdf, and the shipped Table I scenario run
//   on it gives the URDF run's trajectory and metrics;
// - a model with a binary STL through model://, found through GZ_SIM_RESOURCE_PATH;
// - each refusal of load_sdf is one line naming the file, exit 2, through `trackbench run`.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "cli_helpers.h"
#include "sim/robot_model.h"
#include "sim/sdf_model.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {
namespace sdf_test {  // a unity unit holds other test files: no name of theirs is repeated here

namespace fs = std::filesystem;
using testing::count_lines;
using testing::csv_columns;
using testing::error_of;
using testing::json_number;
using testing::read_text;
using testing::run_cli;
using testing::scratch_dir;
using testing::write_text;
using trackbench::testing::kScenarios;
using trackbench::testing::kSource;

// models/diffbot.urdf as a Gazebo user writes it in SDF 1.9: the model frame on the ground under
// the axle, base_link 0.06 m above it (the wheel radius), an `axle` frame on base_link that the
// left wheel and the caster are placed relative to, the right wheel relative to the model. The
// left joint is a revolute without limits about +y of the model frame; the right one a
// continuous joint about +y of its own (child) frame. Same masses, inertias and shapes.
const std::string kTwinSdf = R"(<?xml version="1.0"?>
<sdf version="1.9">
  <model name="diffbot">
    <link name="base_link">
      <pose>0 0 0.06 0 0 0</pose>
      <inertial>
        <pose>-0.10 0 0.02 0 0 0</pose>
        <mass>2.5</mass>
        <inertia>
          <ixx>0.045417</ixx><ixy>0</ixy><ixz>0</ixz><iyy>0.034667</iyy><iyz>0</iyz><izz>0.077417</izz>
        </inertia>
      </inertial>
      <visual name="deck">
        <pose>-0.10 0 0.02 0 0 0</pose>
        <geometry><box><size>0.40 0.46 0.08</size></box></geometry>
        <material><diffuse>0.15 0.35 0.75 1.0</diffuse></material>
      </visual>
      <collision name="deck">
        <pose>-0.10 0 0.02 0 0 0</pose>
        <geometry><box><size>0.40 0.46 0.08</size></box></geometry>
      </collision>
    </link>
    <frame name="axle" attached_to="base_link">
      <pose relative_to="base_link">0 0 0 0 0 0</pose>
    </frame>
    <link name="left_wheel">
      <pose relative_to="axle">0 0.275 0 0 0 0</pose>
      <inertial>
        <mass>0.20</mass>
        <inertia>
          <ixx>0.000195</ixx><ixy>0</ixy><ixz>0</ixz><iyy>0.00036</iyy><iyz>0</iyz><izz>0.000195</izz>
        </inertia>
      </inertial>
      <visual name="tyre">
        <pose>0 0 0 1.5707963267948966 0 0</pose>
        <geometry><cylinder><radius>0.06</radius><length>0.03</length></cylinder></geometry>
        <material><diffuse>0.08 0.08 0.08 1.0</diffuse></material>
      </visual>
      <collision name="tyre">
        <pose>0 0 0 1.5707963267948966 0 0</pose>
        <geometry><cylinder><radius>0.06</radius><length>0.03</length></cylinder></geometry>
      </collision>
    </link>
    <link name="right_wheel">
      <pose>0 -0.275 0.06 0 0 0</pose>
      <inertial>
        <mass>0.20</mass>
        <inertia>
          <ixx>0.000195</ixx><ixy>0</ixy><ixz>0</ixz><iyy>0.00036</iyy><iyz>0</iyz><izz>0.000195</izz>
        </inertia>
      </inertial>
      <visual name="tyre">
        <pose>0 0 0 1.5707963267948966 0 0</pose>
        <geometry><cylinder><radius>0.06</radius><length>0.03</length></cylinder></geometry>
        <material><diffuse>0.08 0.08 0.08 1.0</diffuse></material>
      </visual>
      <collision name="tyre">
        <pose>0 0 0 1.5707963267948966 0 0</pose>
        <geometry><cylinder><radius>0.06</radius><length>0.03</length></cylinder></geometry>
      </collision>
    </link>
    <link name="caster">
      <pose relative_to="axle">-0.28 0 -0.04 0 0 0</pose>
      <inertial>
        <mass>0.05</mass>
        <inertia><ixx>8e-6</ixx><ixy>0</ixy><ixz>0</ixz><iyy>8e-6</iyy><iyz>0</iyz><izz>8e-6</izz></inertia>
      </inertial>
      <visual name="ball">
        <geometry><sphere><radius>0.02</radius></sphere></geometry>
        <material><diffuse>0.6 0.6 0.6 1.0</diffuse></material>
      </visual>
      <collision name="ball">
        <geometry><sphere><radius>0.02</radius></sphere></geometry>
      </collision>
    </link>
    <joint name="left_wheel_joint" type="revolute">
      <parent>base_link</parent>
      <child>left_wheel</child>
      <axis>
        <xyz expressed_in="__model__">0 1 0</xyz>
        <limit><effort>2</effort><velocity>30</velocity></limit>
      </axis>
    </joint>
    <joint name="right_wheel_joint" type="continuous">
      <parent>base_link</parent>
      <child>right_wheel</child>
      <axis>
        <xyz>0 1 0</xyz>
        <limit><effort>2</effort><velocity>30</velocity></limit>
      </axis>
    </joint>
    <joint name="caster_joint" type="fixed">
      <parent>base_link</parent>
      <child>caster</child>
    </joint>
  </model>
</sdf>
)";

// The text with every `from` replaced by `to`; fails the test when `from` is not in it.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  EXPECT_NE(text.find(from), std::string::npos) << from;
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

// The same twin as Gazebo classic's files have it (SDF 1.6): no frames and no relative_to, every
// link posed in the model frame, the left axis in the model frame by use_parent_model_frame.
std::string twin_sdf_1_6() {
  std::string s = replaced(kTwinSdf, "<sdf version=\"1.9\">", "<sdf version=\"1.6\">");
  s = replaced(s, "    <frame name=\"axle\" attached_to=\"base_link\">\n      <pose relative_to=\"base_link\">0 0 0 0 0 0</pose>\n    </frame>\n", "");
  s = replaced(s, "<pose relative_to=\"axle\">0 0.275 0 0 0 0</pose>", "<pose>0 0.275 0.06 0 0 0</pose>");
  s = replaced(s, "<pose relative_to=\"axle\">-0.28 0 -0.04 0 0 0</pose>", "<pose>-0.28 0 0.02 0 0 0</pose>");
  return replaced(s, "<xyz expressed_in=\"__model__\">0 1 0</xyz>",
                  "<xyz>0 1 0</xyz>\n        <use_parent_model_frame>true</use_parent_model_frame>");
}

// ---- the same RobotModel ------------------------------------------------------------------------

// Both are built from the same decimal text; the rotations from rpy by two formulas (urdfdom's
// and ignition's), which agree to a few ulp: 1e-12 is a thousand times that.
constexpr double kSame = 1e-12;

void expect_same_pose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, const std::string& what) {
  EXPECT_LT((a.matrix() - b.matrix()).cwiseAbs().maxCoeff(), kSame) << what << ":\n" << a.matrix() << "\nvs\n" << b.matrix();
}

void expect_same_geometry(const Geometry& a, const Geometry& b, const std::string& what) {
  EXPECT_EQ(a.kind, b.kind) << what;
  EXPECT_LT((a.box_size - b.box_size).cwiseAbs().maxCoeff(), kSame) << what;
  EXPECT_NEAR(a.radius_m, b.radius_m, kSame) << what;
  EXPECT_NEAR(a.length_m, b.length_m, kSame) << what;
}

void expect_same_model(const RobotModel& sdf, const RobotModel& urdf) {
  EXPECT_EQ(sdf.name, urdf.name);
  ASSERT_EQ(sdf.links.size(), urdf.links.size());
  ASSERT_EQ(sdf.joints.size(), urdf.joints.size());
  for (std::size_t i = 0; i < urdf.links.size(); ++i) {
    const LinkModel& a = sdf.links[i];
    const LinkModel& b = urdf.links[i];
    const std::string what = "link " + std::to_string(i) + " '" + b.name + "'";
    EXPECT_EQ(a.name, b.name) << what;
    EXPECT_EQ(a.parent_joint, b.parent_joint) << what;
    EXPECT_NEAR(a.mass_kg, b.mass_kg, kSame) << what;
    expect_same_pose(a.inertial_origin, b.inertial_origin, what + " inertial");
    EXPECT_LT((a.inertia - b.inertia).cwiseAbs().maxCoeff(), kSame) << what;
    ASSERT_EQ(a.collisions.size(), b.collisions.size()) << what;
    for (std::size_t c = 0; c < b.collisions.size(); ++c) {
      expect_same_pose(a.collisions[c].origin, b.collisions[c].origin, what + " collision");
      expect_same_geometry(a.collisions[c].geometry, b.collisions[c].geometry, what + " collision");
    }
    ASSERT_EQ(a.visuals.size(), b.visuals.size()) << what;
    for (std::size_t v = 0; v < b.visuals.size(); ++v) {
      expect_same_pose(a.visuals[v].origin, b.visuals[v].origin, what + " visual");
      expect_same_geometry(a.visuals[v].geometry, b.visuals[v].geometry, what + " visual");
      EXPECT_LT((a.visuals[v].rgba - b.visuals[v].rgba).cwiseAbs().maxCoeff(), 1e-7f) << what;
    }
  }
  for (std::size_t j = 0; j < urdf.joints.size(); ++j) {
    const JointModel& a = sdf.joints[j];
    const JointModel& b = urdf.joints[j];
    const std::string what = "joint '" + b.name + "'";
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.kind, b.kind) << what;
    EXPECT_EQ(a.parent_link, b.parent_link) << what;
    EXPECT_EQ(a.child_link, b.child_link) << what;
    expect_same_pose(a.origin, b.origin, what);
    EXPECT_LT((a.axis - b.axis).cwiseAbs().maxCoeff(), kSame) << what << ": " << a.axis.transpose() << " vs " << b.axis.transpose();
    EXPECT_EQ(a.lower, b.lower) << what;
    EXPECT_EQ(a.upper, b.upper) << what;
    EXPECT_EQ(a.effort_limit, b.effort_limit) << what;
    EXPECT_EQ(a.velocity_limit, b.velocity_limit) << what;
  }
  EXPECT_EQ(sdf.lumped.size(), urdf.lumped.size());
}

TEST(SdfModel, DiffbotsTwinInSdf19LoadsAsTheRobotModelOfItsUrdf) {
  const auto dir = scratch_dir("sim", "sdf_twin");
  const std::string file = write_text(dir / "model.sdf", kTwinSdf);
  const RobotModel sdf = load_sdf(file);
  expect_same_model(sdf, load_urdf(kSource + "/models/diffbot.urdf"));
  // The numbers themselves, read off the file: the tree in urdfdom's order (joints by name),
  // the left wheel 0.275 m to the left of base_link (the axle frame's origin), at its height.
  ASSERT_EQ(sdf.links.size(), 4u);
  EXPECT_EQ(sdf.links[0].name, "base_link");
  EXPECT_EQ(sdf.links[1].name, "caster");
  EXPECT_EQ(sdf.links[2].name, "left_wheel");
  EXPECT_EQ(sdf.links[3].name, "right_wheel");
  const JointModel& left = sdf.joints[static_cast<std::size_t>(sdf.find_joint("left_wheel_joint"))];
  EXPECT_EQ(left.kind, JointModel::Kind::kContinuous);  // a revolute joint without limits
  EXPECT_EQ(left.origin.translation(), Eigen::Vector3d(0.0, 0.275, 0.0));
  EXPECT_EQ(left.axis, Eigen::Vector3d(0.0, 1.0, 0.0));
  EXPECT_EQ(left.effort_limit, 2.0);
  EXPECT_EQ(left.velocity_limit, 30.0);
  const JointModel& caster = sdf.joints[static_cast<std::size_t>(sdf.find_joint("caster_joint"))];
  EXPECT_EQ(caster.kind, JointModel::Kind::kFixed);
  EXPECT_LT((caster.origin.translation() - Eigen::Vector3d(-0.28, 0.0, -0.04)).norm(), kSame);
  EXPECT_EQ(sdf.links[0].mass_kg, 2.5);
  EXPECT_EQ(sdf.links[0].inertial_origin.translation(), Eigen::Vector3d(-0.10, 0.0, 0.02));
  EXPECT_EQ(sdf.links[0].inertia(0, 0), 0.045417);
  EXPECT_GT(sdf.links[0].source_line, 0);  // sdformat keeps the line of each element
  // The wheels are found as in the URDF: r = 0.06 m, b = 0.275 m.
  const WheelJoints wheels = find_wheels(sdf, "left_wheel_joint", "right_wheel_joint");
  EXPECT_EQ(wheels.geometry.wheel_radius_m, 0.06);
  EXPECT_NEAR(wheels.geometry.half_track_m, 0.275, kSame);
}

TEST(SdfModel, DiffbotsTwinInGazeboClassicsSdf16LoadsAsTheRobotModelOfItsUrdf) {
  const auto dir = scratch_dir("sim", "sdf_twin_1_6");
  const std::string file = write_text(dir / "model.sdf", twin_sdf_1_6());
  expect_same_model(load_sdf(file), load_urdf(kSource + "/models/diffbot.urdf"));
}

TEST(SdfModel, AJointFrameOffItsChildLinkBecomesTheLinksFrameAsInAUrdf) {
  // SDF places a joint in its child link's frame (here 0.01 m above the wheel's origin, turned by
  // -pi/2 about x so that its z is the model's +y); URDF has one frame for both. The wheel's
  // contents move into the joint frame: the joint origin is the link pose plus the offset, the
  // collision origin minus it, and the axis z of the joint frame is +y of the root.
  const auto dir = scratch_dir("sim", "sdf_joint_frame");
  std::string s = replaced(kTwinSdf, "    <joint name=\"right_wheel_joint\" type=\"continuous\">\n",
                           "    <joint name=\"right_wheel_joint\" type=\"continuous\">\n"
                           "      <pose>0 0 0.01 -1.5707963267948966 0 0</pose>\n");
  s = replaced(s, "        <xyz>0 1 0</xyz>\n", "        <xyz>0 0 1</xyz>\n");
  const RobotModel m = load_sdf(write_text(dir / "model.sdf", s));
  const JointModel& j = m.joints[static_cast<std::size_t>(m.find_joint("right_wheel_joint"))];
  EXPECT_LT((j.origin.translation() - Eigen::Vector3d(0.0, -0.275, 0.01)).norm(), kSame);
  EXPECT_LT((j.origin.linear() * j.axis - Eigen::Vector3d(0.0, 1.0, 0.0)).norm(), kSame);
  const LinkModel& wheel = m.links[static_cast<std::size_t>(j.child_link)];
  // The collision centre, the wheel's origin, is 0.01 m below the joint: along -z of the model,
  // which is +y of the joint frame (rotated -pi/2 about x).
  EXPECT_LT((wheel.collisions[0].origin.translation() - Eigen::Vector3d(0.0, 0.01, 0.0)).norm(), kSame)
      << wheel.collisions[0].origin.translation().transpose();
  EXPECT_LT((wheel.inertial_origin.translation() - Eigen::Vector3d(0.0, 0.01, 0.0)).norm(), kSame);
  // In the root frame the collision is where the file puts it: (0, -0.275, 0) from base_link.
  EXPECT_LT(((j.origin * wheel.collisions[0].origin).translation() - Eigen::Vector3d(0.0, -0.275, 0.0)).norm(), kSame);
  // The wheels as the kinematics see them: the right one's axis +y of the root (its joint frame's
  // z), so a positive speed drives forward; the track between the joints' origins.
  const WheelJoints wheels = find_wheels(m, "left_wheel_joint", "right_wheel_joint");
  EXPECT_EQ(wheels.right_sign, 1.0);
  EXPECT_NEAR(wheels.geometry.half_track_m, std::hypot(0.55, 0.01) / 2.0, kSame);
}

TEST(SdfModel, AFileIsTakenForSdfByItsRootElementNotOnlyByItsName) {
  const auto dir = scratch_dir("sim", "sdf_detect");
  EXPECT_TRUE(is_sdf_file(write_text(dir / "diffbot.xml", "<?xml version=\"1.0\"?>\n<!-- <robot> -->\n" + kTwinSdf.substr(22))));
  EXPECT_TRUE(is_sdf_file(write_text(dir / "model.sdf", kTwinSdf)));
  EXPECT_FALSE(is_sdf_file(kSource + "/models/diffbot.urdf"));
  EXPECT_FALSE(is_sdf_file(write_text(dir / "robot.sdf", "<?xml version=\"1.0\"?>\n<robot name=\"r\"/>\n")));
  EXPECT_FALSE(is_sdf_file((dir / "missing.sdf").string()));
}

// ---- through the command line: the shipped Table I on the twin ---------------------------------

// The "name": number pairs of a metrics.json.
std::map<std::string, double> json_numbers(const std::string& json) {
  std::map<std::string, double> out;
  for (std::size_t at = json.find('"'); at != std::string::npos; at = json.find('"', at + 1)) {
    const std::size_t end = json.find('"', at + 1);
    if (end == std::string::npos) break;
    if (json.compare(end + 1, 2, ": ") == 0) {
      const double v = json_number(json, json.substr(at + 1, end - at - 1));
      if (!std::isnan(v)) out[json.substr(at + 1, end - at - 1)] = v;
    }
    at = end;
  }
  return out;
}

TEST(SdfModel, TheShippedTableOneOnTheSdfTwinDrivesAsOnTheUrdf) {
  const auto dir = scratch_dir("sim", "sdf_table1");
  fs::create_directories(dir / "diffbot");
  const std::string twin = write_text(dir / "diffbot" / "model.sdf", kTwinSdf);
  for (const std::string entry : {"polar", "lqr"}) {
    const fs::path urdf_out = dir / ("urdf_" + entry), sdf_out = dir / ("sdf_" + entry);
    const auto u = run_cli("run " + kScenarios + "paper/table1.yaml --entry " + entry + " --quiet --out " + urdf_out.string());
    ASSERT_EQ(u.exit_code, 0) << u.output;
    const auto s = run_cli("run " + kScenarios + "paper/table1.yaml --entry " + entry + " --quiet --set robot.urdf=" + twin +
                           " --out " + sdf_out.string());
    ASSERT_EQ(s.exit_code, 0) << s.output;
    EXPECT_EQ(s.output, u.output) << entry;  // nothing more said on the twin
    const std::string ut = read_text(urdf_out / "trajectory.csv"), st = read_text(sdf_out / "trajectory.csv");
    const auto a = csv_columns(ut), b = csv_columns(st);
    ASSERT_EQ(a.at("t").size(), b.at("t").size());
    ASSERT_GT(a.at("t").size(), 1000u);
    double worst_m = 0.0;
    for (std::size_t k = 0; k < a.at("t").size(); ++k)
      worst_m = std::max(worst_m, std::hypot(a.at("x")[k] - b.at("x")[k], a.at("y")[k] - b.at("y")[k]));
    EXPECT_LE(worst_m, 1e-9) << entry;
    // More than that: the same multibody, built from the same numbers (the rotations agree to the
    // last bit), steps the same, so the file is the same byte for byte.
    EXPECT_TRUE(ut == st) << entry << ": trajectory.csv differs, by up to " << worst_m << " m";
    // The same metrics, every one of them, but those that time the machine.
    auto um = json_numbers(read_text(urdf_out / "metrics.json"));
    auto sm = json_numbers(read_text(sdf_out / "metrics.json"));
    for (auto* m : {&um, &sm})
      for (const char* timed : {"wall_time_s", "real_time_factor", "step_time_p50_s", "step_time_p99_s",
                                "step_time_max_s", "step_deadline_misses"})
        EXPECT_EQ(m->erase(timed), 1u) << timed;
    ASSERT_GT(um.size(), 20u);
    EXPECT_EQ(um.size(), sm.size());
    for (const auto& [name, value] : um) {
      ASSERT_TRUE(sm.count(name)) << name;
      EXPECT_EQ(sm.at(name), value) << entry << ": " << name;
    }
    EXPECT_GT(um.at("run_max_error_norm_m"), 0.1);  // a real run: polar lags 0.158 m, lqr's start peaks at 0.124 m
    // scenario.resolved.yaml keeps the SDF file's path.
    const std::string resolved = read_text(sdf_out / "scenario.resolved.yaml");
    EXPECT_NE(resolved.find("  urdf: \"" + twin + "\"\n"), std::string::npos) << resolved;
  }
}

// ---- meshes through model:// ------------------------------------------------------------------

// A binary STL of the box [lo, hi] (80-byte header, count, 50 bytes a triangle).
void stl_box(const fs::path& file, const std::array<float, 3>& lo, const std::array<float, 3>& hi) {
  fs::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary);
  char head[80] = {};
  std::strncpy(head, "binary STL of a box, trackbench's SDF tests", sizeof head - 1);
  out.write(head, sizeof head);
  const auto corner = [&](int i) {
    return std::array<float, 3>{i & 1 ? hi[0] : lo[0], i & 2 ? hi[1] : lo[1], i & 4 ? hi[2] : lo[2]};
  };
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  const std::uint32_t count = 12;
  out.write(reinterpret_cast<const char*>(&count), sizeof count);
  for (const auto& f : faces)
    for (const std::array<int, 3> t : {std::array<int, 3>{f[0], f[1], f[2]}, std::array<int, 3>{f[0], f[2], f[3]}}) {
      const float normal[3] = {0.0f, 0.0f, 0.0f};
      out.write(reinterpret_cast<const char*>(normal), sizeof normal);
      for (int v : t) out.write(reinterpret_cast<const char*>(corner(v).data()), 3 * sizeof(float));
      const std::uint16_t attributes = 0;
      out.write(reinterpret_cast<const char*>(&attributes), sizeof attributes);
    }
}

// A Gazebo model folder `meshbot` in `models`: model.config, model.sdf (the twin, its deck's
// visual a binary STL in millimetres named by `uri`), meshes/deck.stl.
std::string meshbot(const fs::path& models, const std::string& uri) {
  const fs::path folder = models / "meshbot";
  stl_box(folder / "meshes" / "deck.stl", {-200.0f, -230.0f, -40.0f}, {200.0f, 230.0f, 40.0f});
  write_text(folder / "model.config", "<?xml version=\"1.0\"?>\n<model>\n  <name>meshbot</name>\n  <sdf version=\"1.9\">"
                                      "model.sdf</sdf>\n</model>\n");
  std::string s = replaced(kTwinSdf, "<model name=\"diffbot\">", "<model name=\"meshbot\">");
  s = replaced(s, "        <geometry><box><size>0.40 0.46 0.08</size></box></geometry>\n        <material>",
               "        <geometry><mesh><uri>" + uri + "</uri><scale>0.001 0.001 0.001</scale></mesh></geometry>\n"
               "        <material>");
  return write_text(folder / "model.sdf", s);
}

TEST(SdfModel, AMeshThroughModelUriIsFoundInGzSimResourcePathAndRead) {
  const auto dir = scratch_dir("sim", "sdf_model_uri");
  const std::string file = meshbot(dir / "models", "model://meshbot/meshes/deck.stl");
  const RobotModel m = load_sdf(file, {}, model_path_from((dir / "models").string().c_str(), nullptr, nullptr));
  const Geometry& deck = m.links[0].visuals[0].geometry;
  ASSERT_EQ(deck.kind, Geometry::Kind::kMesh);
  EXPECT_EQ(deck.mesh_uri, "model://meshbot/meshes/deck.stl");
  EXPECT_EQ(deck.mesh_path, (dir / "models" / "meshbot" / "meshes" / "deck.stl").string());
  EXPECT_EQ(deck.mesh_scale, Eigen::Vector3d(0.001, 0.001, 0.001));
  ASSERT_TRUE(deck.mesh);
  EXPECT_EQ(deck.mesh->triangles.size(), 12u);
  // The folder holding the model's own folder is found as well (model://NAME where NAME is the
  // SDF file's folder), and through the package path (robot.package_path and the variables).
  EXPECT_EQ(load_sdf(file).links[0].visuals[0].geometry.mesh_path, deck.mesh_path);
  EXPECT_EQ(find_model_folder("meshbot", "/nowhere", package_path_from({(dir / "models").string()}, nullptr, nullptr), {}),
            (dir / "models" / "meshbot").string());

  // Through the command line, with only robot.urdf and GZ_SIM_RESOURCE_PATH set; the resolved
  // scenario holds the folder, so that its run finds the same file.
  fs::create_directories(dir / "elsewhere");
  const std::string copy = write_text(dir / "elsewhere" / "meshbot.sdf", read_text(file));
  const auto r = run_cli("run " + kScenarios + "open_loop_straight.yaml --quiet --set duration_s=2 --set robot.urdf=" +
                             copy + " --out " + (dir / "out").string(),
                         "GZ_SIM_RESOURCE_PATH=" + (dir / "models").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string resolved = read_text(dir / "out" / "scenario.resolved.yaml");
  EXPECT_NE(resolved.find((dir / "models").string()), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("GZ_SIM_RESOURCE_PATH"), std::string::npos) << resolved;
}

TEST(SdfModel, AModelUriThatLeavesItsModelOrNamesAnUnknownModelIsOneLineNamingTheUri) {
  const auto dir = scratch_dir("sim", "sdf_model_uri_bad");
  const PackagePath models = model_path_from((dir / "models").string().c_str(), nullptr, nullptr);
  stl_box(dir / "models" / "other" / "x.stl", {0, 0, 0}, {1, 1, 1});
  const std::string out_of = meshbot(dir / "models", "model://meshbot/../other/x.stl");
  const std::string error = error_of([&] { load_sdf(out_of, {}, models); });
  EXPECT_EQ(error.rfind(out_of + ":", 0), 0u) << error;
  EXPECT_NE(error.find(": model 'meshbot' link 'base_link' visual 'deck': mesh 'model://meshbot/../other/x.stl': "
                       "'../other/x.stl' leads out of model 'meshbot' (a model:// path names a file inside its model "
                       "folder)"),
            std::string::npos)
      << error;

  const std::string unknown = meshbot(dir / "models", "model://no_such_model/meshes/deck.stl");
  const auto r = run_cli("run " + kScenarios + "open_loop_straight.yaml --quiet --set robot.urdf=" + unknown + " --out " +
                             (dir / "out").string(),
                         "GZ_SIM_RESOURCE_PATH=" + (dir / "models").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(count_lines(r.output), 1u) << r.output;
  EXPECT_NE(r.output.find(unknown + ":"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(": model 'meshbot' link 'base_link' visual 'deck': mesh 'model://no_such_model/meshes/deck.stl': "
                          "no model 'no_such_model': looked for a folder 'no_such_model' in "),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find((dir / "models").string() + " (GZ_SIM_RESOURCE_PATH)"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(SdfModel, AMergedIncludeIsFoundThroughTheModelPathWithItsMeshesBesideItsOwnFile) {
  // The caster as a model of its own, brought in by <include merge="true"> (its links become the
  // robot's); its visual a mesh relative to its own model.sdf, as Gazebo resolves it. Without
  // merge="true" it is a nested model: refused.
  const auto dir = scratch_dir("sim", "sdf_include");
  const fs::path ball = dir / "models" / "caster_ball";
  stl_box(ball / "meshes" / "ball.stl", {-0.02f, -0.02f, -0.02f}, {0.02f, 0.02f, 0.02f});
  write_text(ball / "model.config", "<?xml version=\"1.0\"?>\n<model>\n  <name>caster_ball</name>\n  <sdf version=\"1.9\">"
                                    "model.sdf</sdf>\n</model>\n");
  write_text(ball / "model.sdf",
             "<?xml version=\"1.0\"?>\n<sdf version=\"1.9\">\n  <model name=\"caster_ball\">\n    <link name=\"ball\">\n"
             "      <inertial><mass>0.05</mass><inertia><ixx>8e-6</ixx><iyy>8e-6</iyy><izz>8e-6</izz></inertia></inertial>\n"
             "      <collision name=\"ball\"><geometry><sphere><radius>0.02</radius></sphere></geometry></collision>\n"
             "      <visual name=\"ball\"><geometry><mesh><uri>meshes/ball.stl</uri></mesh></geometry></visual>\n"
             "    </link>\n  </model>\n</sdf>\n");
  const std::size_t from = kTwinSdf.find("    <link name=\"caster\">");
  const std::size_t to = kTwinSdf.find("</link>\n", from) + 8;
  std::string with_include = kTwinSdf.substr(0, from) +
                             "    <include merge=\"true\">\n      <uri>model://caster_ball</uri>\n"
                             "      <pose relative_to=\"axle\">-0.28 0 -0.04 0 0 0</pose>\n    </include>\n" +
                             kTwinSdf.substr(to);
  with_include = replaced(with_include, "<child>caster</child>", "<child>ball</child>");
  const PackagePath models = model_path_from((dir / "models").string().c_str(), nullptr, nullptr);
  const RobotModel m = load_sdf(write_text(dir / "merged.sdf", with_include), {}, models);
  const int link = m.find_link("ball");
  ASSERT_GT(link, 0);
  const LinkModel& b = m.links[static_cast<std::size_t>(link)];
  EXPECT_EQ(b.mass_kg, 0.05);
  ASSERT_EQ(b.visuals.size(), 1u);
  EXPECT_EQ(b.visuals[0].geometry.mesh_path, (ball / "meshes" / "ball.stl").string());
  const JointModel& j = m.joints[static_cast<std::size_t>(b.parent_joint)];
  EXPECT_LT((j.origin.translation() - Eigen::Vector3d(-0.28, 0.0, -0.04)).norm(), kSame);

  const std::string nested = write_text(dir / "nested.sdf", replaced(replaced(with_include, "<include merge=\"true\">", "<include>"),
                                                                    "<child>ball</child>", "<child>caster_ball::ball</child>"));
  const std::string error = error_of([&] { load_sdf(nested, {}, models); });
  EXPECT_EQ(error.rfind(nested + ":", 0), 0u) << error;
  EXPECT_NE(error.find("model 'diffbot': nested model 'caster_ball': trackbench reads one model of links and joints (give "
                       "robot.urdf the nested model's own model.sdf, or merge it with <include merge=\"true\">)"),
            std::string::npos)
      << error;
}

TEST(SdfModel, JointKindsAndLimitsAreReadAsAUrdfsWouldBe) {
  // The caster joint made a revolute with limits (+-0.5 rad, stays revolute, SDF's effort -1 is
  // "not given": 0), then a prismatic one (0 to 0.01 m), then a revolute with infinite limits
  // (continuous).
  const auto dir = scratch_dir("sim", "sdf_joints");
  const auto caster_joint = [&](const std::string& type, const std::string& axis) {
    const std::string s = replaced(kTwinSdf, "<joint name=\"caster_joint\" type=\"fixed\">\n      <parent>base_link</parent>\n"
                                             "      <child>caster</child>\n",
                                   "<joint name=\"caster_joint\" type=\"" + type + "\">\n      <parent>base_link</parent>\n"
                                   "      <child>caster</child>\n      <axis>" + axis + "</axis>\n");
    const RobotModel m = load_sdf(write_text(dir / (type + ".sdf"), s));
    return m.joints[static_cast<std::size_t>(m.find_joint("caster_joint"))];
  };
  const JointModel revolute = caster_joint("revolute", "<xyz>0 0 1</xyz><limit><lower>-0.5</lower><upper>0.5</upper></limit>");
  EXPECT_EQ(revolute.kind, JointModel::Kind::kRevolute);
  EXPECT_EQ(revolute.lower, -0.5);
  EXPECT_EQ(revolute.upper, 0.5);
  EXPECT_EQ(revolute.effort_limit, 0.0);
  EXPECT_EQ(revolute.velocity_limit, 0.0);
  EXPECT_EQ(revolute.axis, Eigen::Vector3d(0.0, 0.0, 1.0));
  const JointModel prismatic = caster_joint("prismatic", "<xyz>0 0 2</xyz><limit><lower>0</lower><upper>0.01</upper>"
                                                         "<effort>5</effort></limit>");
  EXPECT_EQ(prismatic.kind, JointModel::Kind::kPrismatic);
  EXPECT_EQ(prismatic.upper, 0.01);
  EXPECT_EQ(prismatic.effort_limit, 5.0);
  EXPECT_EQ(prismatic.axis, Eigen::Vector3d(0.0, 0.0, 1.0));  // normalised
  const JointModel endless = caster_joint("revolute", "<xyz>0 0 1</xyz><limit><lower>-inf</lower><upper>inf</upper></limit>");
  EXPECT_EQ(endless.kind, JointModel::Kind::kContinuous);
  EXPECT_EQ(endless.lower, 0.0);
  EXPECT_EQ(endless.upper, 0.0);
}

// ---- refusals, through `trackbench run` ---------------------------------------------------------

struct Refusal {
  std::string name;  // the file written
  std::string sdf;   // its text
  std::string said;  // what the one line says after "FILE[:LINE]: "
};

// The text without the <inertial> of link `link`.
std::string without_inertial(std::string text, const std::string& link) {
  const std::size_t at = text.find("<link name=\"" + link + "\">");
  const std::size_t from = text.find("      <inertial>", at), to = text.find("</inertial>\n", from) + 12;
  EXPECT_NE(at, std::string::npos);
  text.erase(from, to - from);
  return text;
}

std::vector<Refusal> refusals() {
  const std::string model_open = "  <model name=\"diffbot\">\n";
  const std::string joint = "<joint name=\"right_wheel_joint\" type=\"continuous\">";
  const std::string mass = "<mass>0.05</mass>";
  return {
      {"broken.sdf", replaced(kTwinSdf, "<child>caster</child>", "<child>no_such_link</child>"),
       "model 'diffbot': sdformat refuses it: Child frame with name[no_such_link] specified by joint with "
       "name[caster_joint] not found in model with name[diffbot]."},
      {"malformed.sdf", replaced(kTwinSdf, "    </link>\n    <joint name=\"left_wheel_joint\"", "    <joint name=\"left_wheel_joint\""),
       "malformed XML: XML_ERROR_MISMATCHED_ELEMENT (XMLElement name=link)"},
      {"world.sdf",
       "<?xml version=\"1.0\"?>\n<sdf version=\"1.9\">\n  <world name=\"shop_floor\">\n" +
           kTwinSdf.substr(kTwinSdf.find(model_open), kTwinSdf.find("</sdf>") - kTwinSdf.find(model_open)) +
           "  </world>\n</sdf>\n",
       "a world file (<world name='shop_floor'>), not a model: give robot.urdf the robot's model.sdf"},
      {"two_models.sdf",
       replaced(kTwinSdf, "</sdf>", "  <model name=\"crate\">\n    <link name=\"box\"/>\n  </model>\n</sdf>"),
       "2 models in one file: give robot.urdf the robot's own model.sdf, with one <model>"},
      {"nested.sdf",
       replaced(kTwinSdf, "  </model>\n</sdf>",
                "    <model name=\"sensor_head\">\n      <link name=\"lidar\"/>\n    </model>\n  </model>\n</sdf>"),
       "model 'diffbot': nested model 'sensor_head': trackbench reads one model of links and joints"},
      {"static.sdf", replaced(kTwinSdf, model_open, model_open + "    <static>true</static>\n"),
       "model 'diffbot': a static model (<static>true</static>) stands still"},
      {"world_joint.sdf",
       replaced(kTwinSdf, "<parent>base_link</parent>\n      <child>caster</child>", "<parent>world</parent>\n      <child>caster</child>"),
       "model 'diffbot' joint 'caster_joint': its parent is the world"},
      {"ball.sdf", replaced(kTwinSdf, "<joint name=\"caster_joint\" type=\"fixed\">", "<joint name=\"caster_joint\" type=\"ball\">"),
       "model 'diffbot' joint 'caster_joint': a ball joint; only fixed, revolute, continuous and prismatic joints are supported"},
      {"universal.sdf", replaced(kTwinSdf, joint, "<joint name=\"right_wheel_joint\" type=\"universal\">"),
       "model 'diffbot' joint 'right_wheel_joint': a universal joint; only fixed, revolute, continuous and prismatic"},
      {"screw.sdf", replaced(kTwinSdf, joint, "<joint name=\"right_wheel_joint\" type=\"screw\">"),
       "model 'diffbot' joint 'right_wheel_joint': a screw joint; only fixed, revolute, continuous and prismatic"},
      // No <inertial>: massless (not SDF's 1 kg), and a massless link on a moving joint is refused
      // as in a URDF.
      {"massless_wheel.sdf", without_inertial(kTwinSdf, "left_wheel"),
       "link 'left_wheel': no <inertial>, and joint 'left_wheel_joint' moves it"},
      {"mass_zero.sdf", replaced(kTwinSdf, mass, "<mass>0</mass>"),
       "model 'diffbot' link 'caster': mass must be a finite number > 0, got '0'"},
      {"mass_negative.sdf", replaced(kTwinSdf, mass, "<mass>-0.05</mass>"),
       "model 'diffbot' link 'caster': mass must be a finite number > 0, got '-0.05'"},
      {"mass_nan.sdf", replaced(kTwinSdf, mass, "<mass>nan</mass>"),
       "model 'diffbot' link 'caster': mass must be a finite number > 0, got 'nan'"},
      {"mass_inf.sdf", replaced(kTwinSdf, mass, "<mass>inf</mass>"),
       "model 'diffbot' link 'caster': mass must be a finite number > 0, got 'inf'"},
  };
}

TEST(SdfModel, EachRefusalIsOneLineNamingTheFileWithExitTwo) {
  const auto dir = scratch_dir("sim", "sdf_refusals");
  for (const Refusal& refusal : refusals()) {
    const std::string file = write_text(dir / refusal.name, refusal.sdf);
    const fs::path out = dir / ("out_" + refusal.name);
    const auto r = run_cli("run " + kScenarios + "open_loop_straight.yaml --quiet --set robot.urdf=" + file + " --out " +
                           out.string());
    EXPECT_EQ(r.exit_code, 2) << refusal.name << ": " << r.output;
    EXPECT_EQ(count_lines(r.output), 1u) << refusal.name << ": " << r.output;
    EXPECT_NE(r.output.find(file + ":"), std::string::npos) << refusal.name << ": " << r.output;
    EXPECT_NE(r.output.find(refusal.said), std::string::npos) << refusal.name << ": " << r.output;
    EXPECT_FALSE(fs::exists(out)) << refusal.name;
  }
}

TEST(SdfModel, AMasslessSensorLinkOnAFixedJointIsLumpedAsInAUrdf) {
  // A lidar link with no <inertial> on a fixed joint: massless (sdformat would give it 1 kg),
  // lumped into base_link, said on stderr; the robot keeps the URDF's total mass.
  const auto dir = scratch_dir("sim", "sdf_massless_sensor");
  const std::string file = write_text(
      dir / "model.sdf",
      replaced(kTwinSdf, "    <joint name=\"caster_joint\" type=\"fixed\">",
               "    <link name=\"lidar\">\n      <pose relative_to=\"axle\">0 0 0.1 0 0 0</pose>\n"
               "      <visual name=\"head\"><geometry><cylinder><radius>0.03</radius><length>0.04</length></cylinder>"
               "</geometry></visual>\n    </link>\n    <joint name=\"lidar_joint\" type=\"fixed\">\n"
               "      <parent>base_link</parent>\n      <child>lidar</child>\n    </joint>\n"
               "    <joint name=\"caster_joint\" type=\"fixed\">"));
  const RobotModel m = load_sdf(file);
  ASSERT_EQ(m.lumped.size(), 1u);
  EXPECT_EQ(m.lumped[0].link, "lidar");
  EXPECT_TRUE(m.lumped[0].massless);
  EXPECT_NEAR(m.total_mass_kg(), 2.5 + 0.2 + 0.2 + 0.05, 1e-12);
  const auto r = run_cli("run " + kScenarios + "open_loop_straight.yaml --quiet --set duration_s=1 --set robot.urdf=" + file +
                         " --out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("trackbench: robot: 1 link(s) on fixed joints lumped into their parent as Gazebo does (lidar)"),
            std::string::npos)
      << r.output;
}

}  // namespace sdf_test
}  // namespace
}  // namespace trackbench
