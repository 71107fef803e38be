// Robot descriptions in the shapes their makers publish them (issue 21), written here (no copied
// files), each run through the command line with only robot.urdf and the package path set:
// - TurtleBot3-burger-like: a massless base_footprint root (REP-120) holding base_link by a fixed
//   joint, wheels on base_link turned by rpy -pi/2 and spinning about their own z, a box caster,
//   binary STL visuals in millimetres through package://, massless imu and lidar links;
// - Kobuki-like: the same root and base, two sphere casters, COLLADA visuals;
// - a two-wheel lab robot as xacro writes it out: long names, comments, xmlns:xacro kept on
//   <robot>, joints without <origin>, its wheels two fixed joints below the root and a mesh caster.
// Each: open-loop straight within 1 % of r times the wheel angle, an open-loop spin within 1 % of
// the kinematics' rate, and Kanayama on the figure eight under 1 cm of cross-track error.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_helpers.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

namespace fs = std::filesystem;
using testing::csv_columns;
using testing::fresh_dir;
using testing::json_number;
using testing::read_text;
using testing::run_cli;
using testing::tick_at;
using testing::turned_since;
using testing::write_text;
using trackbench::testing::kScenarios;

// ---- mesh files, written as their tools write them -------------------------------------------

using Corner = std::array<double, 3>;

// The 12 triangles of the box [lo, hi], each as 3 corners.
std::vector<std::array<Corner, 3>> box_triangles(const Corner& lo, const Corner& hi) {
  const auto c = [&](int i) { return Corner{i & 1 ? hi[0] : lo[0], i & 2 ? hi[1] : lo[1], i & 4 ? hi[2] : lo[2]}; };
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  std::vector<std::array<Corner, 3>> out;
  for (const auto& f : faces) {
    out.push_back({c(f[0]), c(f[1]), c(f[2])});
    out.push_back({c(f[0]), c(f[2]), c(f[3])});
  }
  return out;
}

// A binary STL (80-byte header, count, 50 bytes a triangle) of a box, in the file's units.
void write_binary_stl(const fs::path& file, const Corner& lo, const Corner& hi) {
  fs::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary);
  const std::string header = "binary STL written by trackbench's tests, millimetres";
  char head[80] = {};
  std::memcpy(head, header.data(), header.size());
  out.write(head, sizeof head);
  const auto triangles = box_triangles(lo, hi);
  const auto count = static_cast<std::uint32_t>(triangles.size());
  out.write(reinterpret_cast<const char*>(&count), sizeof count);
  for (const auto& t : triangles) {
    const float normal[3] = {0.0f, 0.0f, 0.0f};
    out.write(reinterpret_cast<const char*>(normal), sizeof normal);
    for (const Corner& v : t)
      for (double x : v) {
        const auto f = static_cast<float>(x);
        out.write(reinterpret_cast<const char*>(&f), sizeof f);
      }
    const std::uint16_t attributes = 0;
    out.write(reinterpret_cast<const char*>(&attributes), sizeof attributes);
  }
}

// A COLLADA file of a box, with the <unit> and <up_axis> a modelling tool writes.
void write_box_dae(const fs::path& file, const Corner& lo, const Corner& hi, const std::string& unit_m) {
  fs::create_directories(file.parent_path());
  std::string positions, indices;
  int n = 0;
  for (const auto& t : box_triangles(lo, hi))
    for (const Corner& v : t) {
      positions += std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + " ";
      indices += std::to_string(n++) + " ";
    }
  write_text(file, "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
                   "<COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" version=\"1.4.1\">\n"
                   "  <asset><contributor><authoring_tool>a modeller</authoring_tool></contributor>"
                   "<unit name=\"unit\" meter=\"" + unit_m + "\"/><up_axis>Z_UP</up_axis></asset>\n"
                   "  <library_geometries><geometry id=\"g\"><mesh>\n"
                   "    <source id=\"p\"><float_array id=\"pa\" count=\"" + std::to_string(3 * n) + "\">" + positions +
                   "</float_array>\n"
                   "      <technique_common><accessor source=\"#pa\" count=\"" + std::to_string(n) + "\" stride=\"3\">"
                   "<param name=\"X\" type=\"float\"/><param name=\"Y\" type=\"float\"/><param name=\"Z\" type=\"float\"/>"
                   "</accessor></technique_common></source>\n"
                   "    <vertices id=\"v\"><input semantic=\"POSITION\" source=\"#p\"/></vertices>\n"
                   "    <triangles count=\"" + std::to_string(n / 3) + "\"><input semantic=\"VERTEX\" source=\"#v\" "
                   "offset=\"0\"/><p>" + indices + "</p></triangles>\n"
                   "  </mesh></geometry></library_geometries>\n"
                   "  <library_visual_scenes><visual_scene id=\"s\"><node id=\"n\"><instance_geometry url=\"#g\"/>"
                   "</node></visual_scene></library_visual_scenes>\n"
                   "  <scene><instance_visual_scene url=\"#s\"/></scene>\n</COLLADA>\n");
}

void write_package(const fs::path& dir, const std::string& name) {
  fs::create_directories(dir);
  write_text(dir / "package.xml", "<?xml version=\"1.0\"?>\n<package format=\"3\">\n  <name>" + name +
                                      "</name>\n  <version>1.0.0</version>\n</package>\n");
}

// ---- the descriptions --------------------------------------------------------------------------

// A number as a description writes it (1e-07, 0.0285), not std::to_string's six decimals.
std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string inertial(const std::string& xyz, double mass, double ixx, double iyy, double izz) {
  return "    <inertial>\n      <origin xyz=\"" + xyz + "\" rpy=\"0 0 0\"/>\n      <mass value=\"" + num(mass) +
         "\"/>\n      <inertia ixx=\"" + num(ixx) + "\" ixy=\"0\" ixz=\"0\" iyy=\"" + num(iyy) + "\" iyz=\"0\" izz=\"" +
         num(izz) + "\"/>\n    </inertial>\n";
}

struct Robot {
  std::string urdf;          // path of the description
  std::string package_path;  // the folder holding its package, "" for none
  double r = 0.0, b = 0.0;   // wheel radius and half track, as the description gives them
  std::vector<std::string> lumped;  // the links lumped into others
  std::string casters;              // the casters taken, as stderr and scenario.resolved.yaml say
};

// TurtleBot3-burger-like: 140 x 140 x 143 mm body, wheels r 33 mm at +-80 mm, a box caster 81 mm
// behind the axle reaching 4 mm below the wheels' contact (the real one tilts the body as well).
Robot turtlebot_like(const fs::path& dir) {
  const fs::path pkg = dir / "pkgs" / "tb3_like_description";
  write_package(pkg, "tb3_like_description");
  write_binary_stl(pkg / "meshes" / "bases" / "burger_base.stl", {-70, -70, 0}, {70, 70, 140});
  write_binary_stl(pkg / "meshes" / "wheels" / "left_tire.stl", {-33, -9, -33}, {33, 9, 33});
  write_binary_stl(pkg / "meshes" / "wheels" / "right_tire.stl", {-33, -9, -33}, {33, 9, 33});
  write_binary_stl(pkg / "meshes" / "sensors" / "lds.stl", {-35, -35, -15}, {35, 35, 15});
  const std::string mm = "<mesh filename=\"package://tb3_like_description/meshes/";
  const auto wheel = [&](const std::string& side, double y) {
    return "  <joint name=\"wheel_" + side + "_joint\" type=\"continuous\">\n    <parent link=\"base_link\"/>\n"
           "    <child link=\"wheel_" + side + "_link\"/>\n    <origin xyz=\"0.0 " + std::to_string(y) +
           " 0.023\" rpy=\"-1.57 0 0\"/>\n    <axis xyz=\"0 0 1\"/>\n  </joint>\n"
           "  <link name=\"wheel_" + side + "_link\">\n    <visual>\n      <origin xyz=\"0 0 0\" rpy=\"1.57 0 0\"/>\n"
           "      <geometry>" + mm + "wheels/" + side + "_tire.stl\" scale=\"0.001 0.001 0.001\"/></geometry>\n"
           "      <material name=\"dark\"><color rgba=\"0.3 0.3 0.3 1\"/></material>\n    </visual>\n"
           "    <collision>\n      <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n"
           "      <geometry><cylinder length=\"0.018\" radius=\"0.033\"/></geometry>\n    </collision>\n" +
           inertial("0 0 0", 0.0285, 1.1e-5, 1.1e-5, 2.1e-5) + "  </link>\n";
  };
  const std::string urdf =
      "<?xml version=\"1.0\" ?>\n<robot name=\"turtlebot3_burger_like\">\n"
      "  <link name=\"base_footprint\"/>\n"
      "  <joint name=\"base_joint\" type=\"fixed\">\n    <parent link=\"base_footprint\"/>\n"
      "    <child link=\"base_link\"/>\n    <origin xyz=\"0.0 0.0 0.010\" rpy=\"0 0 0\"/>\n  </joint>\n"
      "  <link name=\"base_link\">\n    <visual>\n      <origin xyz=\"-0.032 0 0.0\" rpy=\"0 0 0\"/>\n"
      "      <geometry>" + mm + "bases/burger_base.stl\" scale=\"0.001 0.001 0.001\"/></geometry>\n    </visual>\n"
      "    <collision>\n      <origin xyz=\"-0.032 0 0.070\" rpy=\"0 0 0\"/>\n"
      "      <geometry><box size=\"0.140 0.140 0.143\"/></geometry>\n    </collision>\n" +
      inertial("-0.032 0 0.070", 0.8257, 8.7e-3, 8.6e-3, 1.46e-2) + "  </link>\n" + wheel("left", 0.08) +
      wheel("right", -0.08) +
      "  <joint name=\"caster_back_joint\" type=\"fixed\">\n    <parent link=\"base_link\"/>\n"
      "    <child link=\"caster_back_link\"/>\n    <origin xyz=\"-0.081 0 -0.004\" rpy=\"-1.57 0 0\"/>\n  </joint>\n"
      "  <link name=\"caster_back_link\">\n    <collision>\n      <origin xyz=\"0 0.001 0\" rpy=\"0 0 0\"/>\n"
      "      <geometry><box size=\"0.030 0.009 0.020\"/></geometry>\n    </collision>\n" +
      inertial("0 0 0", 0.005, 1e-7, 1e-7, 1e-7) + "  </link>\n"
      "  <joint name=\"imu_joint\" type=\"fixed\">\n    <parent link=\"base_link\"/>\n    <child link=\"imu_link\"/>\n"
      "    <origin xyz=\"-0.032 0 0.068\" rpy=\"0 0 0\"/>\n  </joint>\n  <link name=\"imu_link\"/>\n"
      "  <joint name=\"scan_joint\" type=\"fixed\">\n    <parent link=\"base_link\"/>\n    <child link=\"base_scan\"/>\n"
      "    <origin xyz=\"-0.032 0 0.172\" rpy=\"0 0 0\"/>\n  </joint>\n"
      "  <link name=\"base_scan\">\n    <visual>\n      <origin xyz=\"0 0 0.0\" rpy=\"0 0 0\"/>\n"
      "      <geometry>" + mm + "sensors/lds.stl\" scale=\"0.001 0.001 0.001\"/></geometry>\n    </visual>\n"
      "    <collision>\n      <origin xyz=\"0.015 0 -0.0065\" rpy=\"0 0 0\"/>\n"
      "      <geometry><cylinder length=\"0.0315\" radius=\"0.055\"/></geometry>\n    </collision>\n  </link>\n"
      "</robot>\n";
  return {write_text(dir / "turtlebot3_burger_like.urdf", urdf), (dir / "pkgs").string(), 0.033, 0.08,
          {"base_link", "imu_link", "base_scan"}, "caster_back_link (sliding contact)"};
}

// Kobuki-like: a 2.4 kg disc of radius 0.178 m, wheels r 35.2 mm at +-115 mm, sphere casters
// 115 mm ahead and 135 mm behind, COLLADA visuals in metres.
Robot kobuki_like(const fs::path& dir) {
  const fs::path pkg = dir / "pkgs" / "kobuki_like_description";
  write_package(pkg, "kobuki_like_description");
  write_box_dae(pkg / "meshes" / "main_body.dae", {-0.17, -0.17, 0.0}, {0.17, 0.17, 0.1}, "1");
  write_box_dae(pkg / "meshes" / "wheel.dae", {-35.2, -10, -35.2}, {35.2, 10, 35.2}, "0.001");
  const std::string dae = "<mesh filename=\"package://kobuki_like_description/meshes/";
  const auto wheel = [&](const std::string& side, double y) {
    return "  <joint name=\"wheel_" + side + "_joint\" type=\"continuous\">\n    <parent link=\"base_link\"/>\n"
           "    <child link=\"wheel_" + side + "_link\"/>\n    <origin xyz=\"0.00 " + std::to_string(y) +
           " 0.0250\" rpy=\"-1.57079632679 0 0\"/>\n    <axis xyz=\"0 0 1\"/>\n  </joint>\n"
           "  <link name=\"wheel_" + side + "_link\">\n    <visual>\n      <geometry>" + dae +
           "wheel.dae\"/></geometry>\n      <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n    </visual>\n"
           "    <collision>\n      <geometry><cylinder length=\"0.0206\" radius=\"0.0352\"/></geometry>\n"
           "      <origin rpy=\"0 0 0\" xyz=\"0 0 0\"/>\n    </collision>\n" +
           inertial("0 0 0", 0.01, 0.001, 0.001, 0.001) + "  </link>\n";
  };
  const auto caster = [&](const std::string& name, double x) {
    return "  <joint name=\"" + name + "_joint\" type=\"fixed\">\n    <parent link=\"base_link\"/>\n"
           "    <child link=\"" + name + "_link\"/>\n    <origin xyz=\"" + std::to_string(x) +
           " 0.0 0.007\" rpy=\"0 0 0\"/>\n  </joint>\n  <link name=\"" + name + "_link\">\n"
           "    <collision>\n      <geometry><sphere radius=\"0.0172\"/></geometry>\n    </collision>\n" +
           inertial("0 0 0", 0.01, 0.001, 0.001, 0.001) + "  </link>\n";
  };
  const std::string urdf =
      "<?xml version=\"1.0\"?>\n<robot name=\"kobuki_like\">\n  <link name=\"base_footprint\"/>\n"
      "  <joint name=\"base_joint\" type=\"fixed\">\n    <origin xyz=\"0 0 0.0102\" rpy=\"0 0 0\"/>\n"
      "    <parent link=\"base_footprint\"/>\n    <child link=\"base_link\"/>\n  </joint>\n"
      "  <link name=\"base_link\">\n    <visual>\n      <geometry>" + dae + "main_body.dae\"/></geometry>\n"
      "      <origin xyz=\"0.001 0 0.05199\" rpy=\"0 0 0\"/>\n    </visual>\n"
      "    <collision>\n      <geometry><cylinder length=\"0.10938\" radius=\"0.178\"/></geometry>\n"
      "      <origin xyz=\"0.0 0 0.05949\" rpy=\"0 0 0\"/>\n    </collision>\n" +
      inertial("0.01 0 0", 2.4, 0.019995, 0.019995, 0.03675) + "  </link>\n" + wheel("left", 0.115) +
      wheel("right", -0.115) + caster("caster_front", 0.115) + caster("caster_back", -0.135) +
      "  <joint name=\"gyro_joint\" type=\"fixed\">\n    <axis xyz=\"0 1 0\"/>\n"
      "    <origin xyz=\"0.056 0.062 0.0202\" rpy=\"0 0 0\"/>\n    <parent link=\"base_link\"/>\n"
      "    <child link=\"gyro_link\"/>\n  </joint>\n  <link name=\"gyro_link\">\n" +
      inertial("0 0 0", 0.001, 1e-6, 1e-6, 1e-6) + "  </link>\n</robot>\n";
  return {write_text(dir / "kobuki_like.urdf", urdf), (dir / "pkgs").string(), 0.0352, 0.115,
          {"base_link", "gyro_link"}, "caster_back_link (ball), caster_front_link (ball)"};
}

// A lab robot as xacro writes it out: the generated-file comment, xmlns:xacro on <robot>, long
// prefixed names, fixed joints without <origin>, the wheels on a plate two fixed joints below the
// root, and a skid of mesh collision (binary STL in metres) as its caster.
Robot lab_robot_like(const fs::path& dir) {
  write_binary_stl(dir / "meshes" / "skid.stl", {-0.01, -0.01, -0.012}, {0.01, 0.01, 0.0});
  const std::string p = "lab_diff_drive_robot_v2_";
  const auto wheel = [&](const std::string& side, double y) {
    return "  <!-- wheel " + side + " (from macro wheel_assembly) -->\n"
           "  <link name=\"" + p + side + "_drive_wheel_link\">\n" +
           inertial("0 0 0", 0.12, 6.5e-5, 1.2e-4, 6.5e-5) +
           "    <collision>\n      <origin rpy=\"1.5707963267948966 0 0\" xyz=\"0 0 0\"/>\n"
           "      <geometry>\n        <cylinder length=\"0.025\" radius=\"0.045\"/>\n      </geometry>\n"
           "    </collision>\n  </link>\n"
           "  <joint name=\"" + p + side + "_drive_wheel_joint\" type=\"continuous\">\n"
           "    <parent link=\"" + p + "motor_plate_link\"/>\n    <child link=\"" + p + side + "_drive_wheel_link\"/>\n"
           "    <origin rpy=\"0 0 0\" xyz=\"0 " + std::to_string(y) + " 0\"/>\n    <axis xyz=\"0 1 0\"/>\n"
           "    <limit effort=\"1.2\" velocity=\"12.0\"/>\n  </joint>\n";
  };
  const std::string urdf =
      "<?xml version=\"1.0\" ?>\n"
      "<!-- =================================================================================== -->\n"
      "<!-- |    This document was autogenerated by xacro from lab_robot.urdf.xacro            | -->\n"
      "<!-- |    EDITING THIS FILE BY HAND IS NOT RECOMMENDED                                   | -->\n"
      "<!-- =================================================================================== -->\n"
      "<robot name=\"lab_diff_drive_robot_v2\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n"
      "  <link name=\"" + p + "base_footprint\"/>\n"
      "  <joint name=\"" + p + "base_footprint_to_base_link_joint\" type=\"fixed\">\n"
      "    <parent link=\"" + p + "base_footprint\"/>\n    <child link=\"" + p + "base_link\"/>\n  </joint>\n"
      "  <link name=\"" + p + "base_link\">\n" + inertial("-0.05 0 0.09", 1.6, 6.0e-3, 8.0e-3, 1.1e-2) +
      "    <collision>\n      <origin rpy=\"0 0 0\" xyz=\"-0.05 0 0.09\"/>\n"
      "      <geometry>\n        <box size=\"0.26 0.2 0.08\"/>\n      </geometry>\n    </collision>\n  </link>\n"
      "  <joint name=\"" + p + "motor_plate_joint\" type=\"fixed\">\n    <origin rpy=\"0 0 0\" xyz=\"0 0 0.045\"/>\n"
      "    <parent link=\"" + p + "base_link\"/>\n    <child link=\"" + p + "motor_plate_link\"/>\n  </joint>\n"
      "  <link name=\"" + p + "motor_plate_link\">\n" + inertial("0 0 0", 0.3, 4e-4, 2e-4, 6e-4) + "  </link>\n" +
      wheel("left", 0.125) + wheel("right", -0.125) +
      "  <joint name=\"" + p + "rear_skid_joint\" type=\"fixed\">\n    <origin rpy=\"0 0 0\" xyz=\"-0.16 0 0.012\"/>\n"
      "    <parent link=\"" + p + "base_link\"/>\n    <child link=\"" + p + "rear_skid_link\"/>\n  </joint>\n"
      "  <link name=\"" + p + "rear_skid_link\">\n" + inertial("0 0 -0.006", 0.02, 1e-6, 1e-6, 1e-6) +
      "    <collision>\n      <geometry>\n        <mesh filename=\"meshes/skid.stl\"/>\n      </geometry>\n"
      "    </collision>\n  </link>\n"
      "  <joint name=\"" + p + "imu_joint\" type=\"fixed\">\n    <parent link=\"" + p + "base_link\"/>\n"
      "    <child link=\"" + p + "imu_link\"/>\n  </joint>\n  <link name=\"" + p + "imu_link\"/>\n"
      "</robot>\n";
  return {write_text(dir / "lab_robot.urdf", urdf), "", 0.045, 0.125,
          {p + "base_link", p + "motor_plate_link", p + "imu_link"}, p + "rear_skid_link (sliding contact)"};
}

// ---- runs --------------------------------------------------------------------------------------

std::string package_set(const Robot& robot) {
  return robot.package_path.empty() ? "" : " --set robot.package_path=[" + robot.package_path + "]";
}

// An open-loop run of 10 s at the wheel speeds given; its trajectory.csv columns.
testing::CsvColumns open_loop(const Robot& robot, const fs::path& out, double wl, double wr, std::string* output) {
  const std::string scenario = write_text(
      out.string() + ".yaml", "duration_s: 10\nreference: {type: line, speed_mps: 0}\n"
                              "controller: {name: open_loop, mode: wheel_speeds, schedule: [[0, " +
                                  std::to_string(wl) + ", " + std::to_string(wr) + "]]}\nrobot:\n  urdf: " +
                                  robot.urdf + "\n");
  const auto r = run_cli("run " + scenario + " --quiet" + package_set(robot) + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  if (output) *output = r.output;
  return csv_columns(read_text(out / "trajectory.csv"));
}

void expect_drives_as_published(const Robot& robot, const fs::path& dir) {
  // Straight: both wheels at 5 rad/s; the distance covered after the 1 s start, against r times
  // the mean wheel angle over the same span.
  std::string said;
  const auto straight = open_loop(robot, dir / "straight", 5.0, 5.0, &said);
  const std::size_t k0 = tick_at(straight, 1.0), k1 = straight.at("t").size() - 1;
  const double covered = std::hypot(straight.at("x")[k1] - straight.at("x")[k0], straight.at("y")[k1] - straight.at("y")[k0]);
  const auto a = turned_since(straight, 1.0);
  const double rolled = robot.r * (a.left + a.right) / 2.0;
  EXPECT_GT(rolled, 1.0);
  EXPECT_NEAR(covered, rolled, 0.01 * rolled) << "covered " << covered << " m, r times the wheel angle " << rolled;
  // Straight after the start: the heading changes by under 1 mrad from t = 1 s on. (The start
  // itself turns a light robot by up to 2 degrees: the paper's motor spins its small wheels up
  // faster than they grip, and the two slip unequally; docs/physics.md.)
  EXPECT_LT(std::abs(straight.at("theta")[k1] - straight.at("theta")[k0]), 1e-3);
  EXPECT_LT(std::abs(straight.at("theta")[k0]), 0.05);

  // What was lumped and which casters were taken: one line each on stderr.
  std::string lumped_line;
  for (std::size_t from = 0; (from = said.find("trackbench: robot: ", from)) != std::string::npos; ++from)
    if (said.find("lumped", from) < said.find('\n', from)) lumped_line = said.substr(from, said.find('\n', from) - from);
  EXPECT_EQ(lumped_line.rfind("trackbench: robot: " + std::to_string(robot.lumped.size()) +
                                  " link(s) on fixed joints lumped into their parent as Gazebo does (", 0), 0u)
      << said;
  for (const std::string& name : robot.lumped) EXPECT_NE(lumped_line.find(name), std::string::npos) << name << ": " << said;
  // A caster taken by its ground contact is said on stderr; a ball (a classic caster) only in the
  // resolved file.
  const bool said_on_stderr = robot.casters.find("sliding") != std::string::npos;
  EXPECT_EQ(said.find("trackbench: robot: caster(s) found in the URDF: " + robot.casters + "\n") != std::string::npos,
            said_on_stderr)
      << said;
  const std::string resolved = read_text(dir / "straight" / "scenario.resolved.yaml");
  EXPECT_NE(resolved.find("# found in the URDF: " + robot.casters + "\n"), std::string::npos) << resolved;
  for (const std::string& name : robot.lumped) EXPECT_NE(resolved.find("'" + name + "'"), std::string::npos) << resolved;

  // Spin: -4 / +4 rad/s; the yaw turned over t in [2, 10] s against r (wr - wl) / (2 b) of the
  // measured wheel angles.
  const auto spin = open_loop(robot, dir / "spin", -4.0, 4.0, nullptr);
  const auto w = turned_since(spin, 2.0);
  const double turned = w.heading;
  const double kinematic = robot.r * (w.right - w.left) / (2.0 * robot.b);
  EXPECT_GT(kinematic, 5.0);
  EXPECT_NEAR(turned, kinematic, 0.01 * kinematic) << "turned " << turned << " rad, the kinematics say " << kinematic;

  // Kanayama on the 2 m by 1 m figure eight, after the 0.1 m start offset is taken up (10 s).
  const auto eight = run_cli("run " + kScenarios + "figure_eight.yaml --entry kanayama --quiet --set robot.urdf=" +
                             robot.urdf + package_set(robot) + " --set metrics.window_start_s=10 --out " +
                             (dir / "eight").string());
  ASSERT_EQ(eight.exit_code, 0) << eight.output;
  const std::string metrics = read_text(dir / "eight" / "metrics.json");
  EXPECT_LT(json_number(metrics, "max_cross_track_m"), 0.01) << metrics;
}

TEST(PublishedRobots, ATurtleBot3BurgerLikeDescriptionDrivesAsPublished) {
  const auto dir = fresh_dir("published_tb3");
  expect_drives_as_published(turtlebot_like(dir), dir);
}

TEST(PublishedRobots, AKobukiLikeDescriptionDrivesAsPublished) {
  const auto dir = fresh_dir("published_kobuki");
  expect_drives_as_published(kobuki_like(dir), dir);
}

TEST(PublishedRobots, AXacroGeneratedLabRobotDrivesAsPublished) {
  const auto dir = fresh_dir("published_lab");
  expect_drives_as_published(lab_robot_like(dir), dir);
}

TEST(PublishedRobots, AFoundBoxCasterDragsUnderAMilliNewtonMetrePerWheelOnAStraightRun) {
  // Steady wheel torque over t in [3, 10] s at 5 rad/s: the motor pushes only against what drags
  // (the caster; rolling losses are in the motor model). The issue measured 3-4 mN m per wheel
  // while the box caster was taken for part of the body.
  const auto dir = fresh_dir("published_tb3_drag");
  const auto c = open_loop(turtlebot_like(dir), dir / "straight", 5.0, 5.0, nullptr);
  double sum[2] = {0.0, 0.0};
  std::size_t n = 0;
  for (std::size_t k = tick_at(c, 3.0); k < c.at("t").size(); ++k, ++n) {
    sum[0] += std::abs(c.at("tau_l")[k]);
    sum[1] += std::abs(c.at("tau_r")[k]);
  }
  ASSERT_GT(n, 600u);
  EXPECT_LT(sum[0] / static_cast<double>(n), 1e-3);
  EXPECT_LT(sum[1] / static_cast<double>(n), 1e-3);
}

TEST(PublishedRobots, AXacroFileIsOneLineSayingToExpandItFirst) {
  const auto dir = fresh_dir("published_xacro");
  const std::string xacro = write_text(dir / "robot.urdf.xacro",
                                       "<?xml version=\"1.0\"?>\n<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n"
                                       "  <xacro:property name=\"r\" value=\"0.033\"/>\n</robot>\n");
  const auto r = run_cli("run " + kScenarios + "open_loop_straight.yaml --quiet --set robot.urdf=" + xacro + " --out " +
                         (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(testing::count_lines(r.output), 1u) << r.output;
  EXPECT_NE(r.output.find(xacro + ": a xacro file, not a URDF: expand it first (`xacro robot.urdf.xacro > robot.urdf`"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(PublishedRobots, AMasslessLinkOnAMovingJointIsOneLineNamingIt) {
  const auto dir = fresh_dir("published_massless_moving");
  std::string urdf = read_text(turtlebot_like(dir).urdf);
  const std::string with = "  <link name=\"wheel_left_link\">";
  // The left wheel's inertial taken out: it moves, so it cannot be lumped.
  const std::size_t at = urdf.find(with);
  const std::size_t from = urdf.find("    <inertial>", at), to = urdf.find("</inertial>\n", from) + 12;
  urdf.erase(from, to - from);
  const std::string file = write_text(dir / "massless_wheel.urdf", urdf);
  const auto r = run_cli("run " + kScenarios + "open_loop_straight.yaml --quiet --set robot.urdf=" + file +
                         " --set robot.package_path=[" + (dir / "pkgs").string() + "] --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(testing::count_lines(r.output), 1u) << r.output;
  EXPECT_NE(r.output.find(file + ":"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("link 'wheel_left_link': no <inertial>, and joint 'wheel_left_joint' moves it"), std::string::npos)
      << r.output;
}

}  // namespace
}  // namespace trackbench
