// Meshes in URDFs: where package:// and file:// URIs lead, what the mesh files hold once read
// (STL scale, COLLADA unit and up axis, OBJ colour), the wheel cylinder fitted to a mesh, and a
// robot of our own made of meshes (tests/sim/fixtures/make_mesh_robot.py) driven through the CLI
// to the same agreement with the kinematics as models/diffbot.urdf, and refused with one line for
// every kind of bad mesh.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <sstream>
#include <vector>

#include "cli_helpers.h"
#include "core/error.h"
#include "core/kinematics.h"
#include "sim/mesh_file.h"
#include "sim/package_path.h"
#include "sim/robot_model.h"
#include "sim/world.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::read_text;
using testing::run_cli;
using testing::write_text;

using trackbench::testing::kSource;

using testing::error_of;

// ---- URI resolution --------------------------------------------------------------------------

void write_package_xml(const fs::path& dir, const std::string& name) {
  fs::create_directories(dir);
  write_text(dir / "package.xml", "<?xml version=\"1.0\"?>\n<package format=\"2\">\n  <name> " + name +
                                      " </name>\n  <version>1.0.0</version>\n</package>\n");
}

TEST(PackageUri, APackageIsAFolderOfItsNameOrAFolderWhosePackageXmlNamesIt) {
  const fs::path root = fresh_dir("uri_package_xml");
  fs::create_directories(root / "a" / "by_folder");                          // package://by_folder, no package.xml
  write_package_xml(root / "a" / "src" / "robot_src", "robot_description");  // two levels below a
  PackagePath path;
  path.entries.push_back({(root / "a").string(), "robot.package_path"});
  EXPECT_EQ(find_package("by_folder", path), (root / "a" / "by_folder").string());
  EXPECT_EQ(find_package("robot_description", path), (root / "a" / "src" / "robot_src").string());
  // The folder's own name is not the package's: robot_src is only found as a direct child.
  EXPECT_EQ(find_package("robot_src", path), "");
  EXPECT_EQ(resolve_uri("package://robot_description/meshes/../meshes/base.stl", "/unused", path),
            (root / "a" / "src" / "robot_src" / "meshes" / "base.stl").string());
  // An entry that is itself the package (a ROS_PACKAGE_PATH of one package).
  PackagePath itself;
  itself.entries.push_back({(root / "a" / "src" / "robot_src").string(), "ROS_PACKAGE_PATH"});
  EXPECT_EQ(find_package("robot_description", itself), (root / "a" / "src" / "robot_src").string());
}

TEST(PackageUri, TheSearchStopsKMaxPackageSearchDepthLevelsDown) {
  // kMaxPackageSearchDepth = 3: root/1/2/3 is searched, root/1/2/3/4 is not.
  const fs::path root = fresh_dir("uri_depth");
  write_package_xml(root / "1" / "2" / "three", "three");
  write_package_xml(root / "1" / "2" / "3" / "four", "four");
  PackagePath path;
  path.entries.push_back({root.string(), "robot.package_path"});
  EXPECT_EQ(find_package("three", path), (root / "1" / "2" / "three").string());
  EXPECT_EQ(find_package("four", path), "");
}

TEST(PackageUri, TheScenarioComesBeforeTrackbenchPackagePathWhichComesBeforeRosPackagePath) {
  const fs::path root = fresh_dir("uri_order");
  for (const char* d : {"scenario", "tb1", "tb2", "ros"}) fs::create_directories(root / d / "pkg");
  const std::string tb = (root / "tb1").string() + "::" + (root / "tb2").string();  // an empty entry is skipped
  const std::string ros = (root / "ros").string();
  PackagePath all = package_path_from({(root / "scenario").string()}, tb.c_str(), ros.c_str());
  ASSERT_EQ(all.entries.size(), 4u);
  EXPECT_EQ(all.entries[1].from, "TRACKBENCH_PACKAGE_PATH");
  EXPECT_EQ(all.entries[3].from, "ROS_PACKAGE_PATH");
  EXPECT_EQ(find_package("pkg", all), (root / "scenario" / "pkg").string());
  EXPECT_EQ(find_package("pkg", package_path_from({}, tb.c_str(), ros.c_str())), (root / "tb1" / "pkg").string());
  EXPECT_EQ(find_package("pkg", package_path_from({}, nullptr, ros.c_str())), (root / "ros" / "pkg").string());
}

TEST(PackageUri, FileUrisAreAbsoluteAndPlainNamesAreRelativeToTheUrdf) {
  const PackagePath none;
  EXPECT_EQ(resolve_uri("file:///opt/robot/meshes/base%20plate.stl", "/u", none), "/opt/robot/meshes/base plate.stl");
  EXPECT_EQ(resolve_uri("meshes/wheel.dae", "/robots/r/urdf", none), "/robots/r/urdf/meshes/wheel.dae");
  EXPECT_EQ(resolve_uri("../meshes/wheel.dae", "/robots/r/urdf", none), "/robots/r/meshes/wheel.dae");
  EXPECT_EQ(resolve_uri("/abs/wheel.dae", "/robots/r/urdf", none), "/abs/wheel.dae");
  EXPECT_EQ(error_of([&] { resolve_uri("file://host/wheel.stl", "/u", none); }),
            "a file:// URI names an absolute path: file:///path/to/file (no host)");
  EXPECT_EQ(error_of([&] { resolve_uri("https://example.org/wheel.stl", "/u", none); }),
            "the scheme 'https://' is not supported (package://, file:// or a path relative to the URDF)");
}

TEST(PackageUri, AnUnknownPackageSaysEveryFolderItLookedIn) {
  PackagePath path = package_path_from({"/nowhere/a"}, "/nowhere/b", nullptr);
  EXPECT_EQ(error_of([&] { resolve_uri("package://ghost/m.stl", "/u", path); }),
            "no package 'ghost' in the package path: looked for a folder 'ghost' or a package.xml named 'ghost' up "
            "to 3 levels below /nowhere/a (robot.package_path), /nowhere/b (TRACKBENCH_PACKAGE_PATH)");
  EXPECT_EQ(error_of([&] { resolve_uri("package://ghost/m.stl", "/u", PackagePath{}); }),
            "no package 'ghost': the package path is empty (set robot.package_path, TRACKBENCH_PACKAGE_PATH or "
            "ROS_PACKAGE_PATH)");
}

// ---- mesh files ------------------------------------------------------------------------------

// An ASCII STL of the box [lo, hi] (12 triangles; the winding does not matter for bounds).
std::string box_stl(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::ostringstream s;
  s << "solid box\n";
  const auto corner = [&](int i) {
    return Eigen::Vector3d(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  };
  const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  for (const auto& f : faces)
    for (const auto& tri : {std::array<int, 3>{f[0], f[1], f[2]}, std::array<int, 3>{f[0], f[2], f[3]}}) {
      s << "facet normal 0 0 0\n outer loop\n";
      for (int i : tri) s << "  vertex " << corner(i).x() << " " << corner(i).y() << " " << corner(i).z() << "\n";
      s << " endloop\nendfacet\n";
    }
  s << "endsolid box\n";
  return s.str();
}

// One triangle spanning (x, 0, 0), (0, y, 0), (0, 0, z) in the file's units.
std::string triangle_dae(double x, double y, double z, const std::string& unit_m, const std::string& up_axis) {
  std::ostringstream s;
  s << R"(<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit meter=")"
    << unit_m << R"("/><up_axis>)" << up_axis << R"(</up_axis></asset>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="9">)"
    << x << " 0 0 0 " << y << " 0 0 0 " << z << R"(</float_array>
      <technique_common><accessor source="#pa" count="3" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node></visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)";
  return s.str();
}

void expect_box(const Eigen::AlignedBox3d& b, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  // Float vertices: 1e-6 m is about 10 float ulps at these sizes.
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(b.min()(i), lo(i), 1e-6) << "axis " << i;
    EXPECT_NEAR(b.max()(i), hi(i), 1e-6) << "axis " << i;
  }
}

TEST(MeshFile, AnStlInMillimetresWithScale0001HasItsBoundsInMetres) {
  // A 400 x 460 x 80 mm box from (-190, -230, 0) mm: the URDF's scale 0.001 gives
  // [-0.19, 0.21] x [-0.23, 0.23] x [0, 0.08] m in the link's visual frame.
  const fs::path dir = fresh_dir("mesh_stl_scale");
  write_text(dir / "deck.stl", box_stl({-190, -230, 0}, {210, 230, 80}));
  const std::string urdf = write_text(dir / "r.urdf", R"(<?xml version="1.0"?>
<robot name="r"><link name="base_link">
  <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  <visual><geometry><mesh filename="deck.stl" scale="0.001 0.001 0.001"/></geometry></visual>
</link></robot>)");
  const RobotModel m = load_urdf(urdf);
  const Geometry& g = m.links[0].visuals[0].geometry;
  ASSERT_EQ(g.kind, Geometry::Kind::kMesh);
  EXPECT_EQ(g.mesh_path, (dir / "deck.stl").string());
  EXPECT_EQ(g.mesh->triangles.size(), 12u);
  expect_box(g.mesh->bounds(g.mesh_scale), {-0.19, -0.23, 0.0}, {0.21, 0.23, 0.08});
  // No URDF material and an STL names no colour: the default grey.
  EXPECT_EQ(m.links[0].visuals[0].rgba, Eigen::Vector4f(0.7f, 0.7f, 0.7f, 1.0f));
}

TEST(MeshFile, ColladaUnitIsAppliedAndItsUpAxisIsIgnoredAsRosToolsDo) {
  // A triangle to (1, 0, 0), (0, 2, 0), (0, 0, 3) cm: in metres (0.01, 0.02, 0.03) along the
  // file's own x, y, z whatever <up_axis> says (assimp alone would turn Z_UP into Y up, putting
  // the 3 cm along y).
  const fs::path dir = fresh_dir("mesh_collada_axes");
  for (const std::string up : {"Z_UP", "Y_UP"}) {
    const std::string file = write_text(dir / ("t_" + up + ".dae"), triangle_dae(1, 2, 3, "0.01", up));
    const auto mesh = load_mesh_file(file);
    expect_box(mesh->bounds(), {0, 0, 0}, {0.01, 0.02, 0.03});
  }
}

TEST(MeshFile, AnObjTakesTheDiffuseColourOfItsMtl) {
  const fs::path dir = fresh_dir("mesh_obj");
  write_text(dir / "m.mtl", "newmtl paint\nKd 0.2 0.4 0.6\n");
  write_text(dir / "m.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0.5\nusemtl paint\nf 1 2 3 4\n");
  const auto mesh = load_mesh_file((dir / "m.obj").string());
  EXPECT_EQ(mesh->triangles.size(), 2u);  // the quad, triangulated
  expect_box(mesh->bounds(), {0, 0, 0}, {1, 1, 0.5});
  ASSERT_TRUE(mesh->diffuse_rgba.has_value());
  EXPECT_NEAR((*mesh->diffuse_rgba - Eigen::Vector4f(0.2f, 0.4f, 0.6f, 1.0f)).norm(), 0.0f, 1e-6f);
}

TEST(MeshFile, AnotherFormatIsRefusedByName) {
  const fs::path dir = fresh_dir("mesh_format");
  const std::string file = write_text(dir / "m.ply", "ply\n");
  EXPECT_EQ(error_of([&] { load_mesh_file(file); }), "mesh format '.ply' is not supported (STL, OBJ or COLLADA .dae)");
}

TEST(MeshCollision, ARearSkidMeshTipsTheRobotBackByTheAngleItsScaledHullOrBoxAllows) {
  // Two wheels (r = 0.06 m) and, instead of a caster, a skid whose collision is a 2 x 2 x 5 cm box
  // mesh hanging below a point 0.30 m behind the axle, scaled by s along z. The chassis' centre of
  // mass is behind the axle, so the robot tips back about the axle until the skid's rear bottom
  // corner (x = -0.31, z = -0.05 s) reaches the ground: 0.06 - 0.31 sin(p) - 0.05 s cos(p) = 0.
  // s = 1 gives p = 0.0323 rad, s = 1.1 p = 0.0162 rad. The hull has Bullet's margin (1 mm, set in
  // sim/world.cpp) outside its points, so it stops 0.001 / 0.31 = 0.0032 rad earlier; the box
  // keeps its margin inside. 0.0015 rad allowed: the contact's slop (about 0.3 mm) over 0.31 m.
  const fs::path dir = fresh_dir("mesh_collision_skid");
  write_text(dir / "skid.stl", box_stl({-0.01, -0.01, -0.05}, {0.01, 0.01, 0.0}));
  for (const double s : {1.0, 1.1}) {
    const std::string urdf = write_text(dir / "r.urdf", R"(<?xml version="1.0"?>
<robot name="r">
  <link name="base_link">
    <inertial><origin xyz="-0.1 0 0"/><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="skid">
    <inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><geometry><mesh filename="skid.stl" scale="1 1 )" +
                                                            std::to_string(s) + R"("/></geometry></collision>
  </link>
  <link name="l"><inertial><mass value="0.2"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
    <collision><geometry><sphere radius="0.06"/></geometry></collision></link>
  <link name="r"><inertial><mass value="0.2"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
    <collision><geometry><sphere radius="0.06"/></geometry></collision></link>
  <joint name="lj" type="continuous"><parent link="base_link"/><child link="l"/><origin xyz="0 0.2 0"/><axis xyz="0 1 0"/></joint>
  <joint name="rj" type="continuous"><parent link="base_link"/><child link="r"/><origin xyz="0 -0.2 0"/><axis xyz="0 1 0"/></joint>
  <joint name="sj" type="fixed"><parent link="base_link"/><child link="skid"/><origin xyz="-0.3 0 0"/></joint>
</robot>)");
    const RobotModel m = load_urdf(urdf);
    const WheelJoints w = find_wheels(m, "lj", "rj");
    // The tip angle, by bisection of the contact condition above, with the shape's outer margin.
    const auto tip_angle = [s](double margin_m) {
      double lo = 0.0, hi = 0.5;
      for (int i = 0; i < 60; ++i) {
        const double mid = (lo + hi) / 2.0;
        (0.06 - 0.31 * std::sin(mid) - 0.05 * s * std::cos(mid) - margin_m > 0.0 ? lo : hi) = mid;
      }
      return lo;
    };
    for (const auto mode : {PhysicsSettings::MeshCollision::kHull, PhysicsSettings::MeshCollision::kBox}) {
      const bool hull = mode == PhysicsSettings::MeshCollision::kHull;
      PhysicsSettings physics;
      physics.mesh_collision = mode;
      physics.casters = {caster_named(m, w, "skid")};
      World world(m, w, physics, Pose2{});
      for (int i = 0; i < 2000; ++i) world.step();
      const Eigen::Matrix3d R = world.root_transform().linear();
      const double pitch = std::abs(std::atan2(-R(2, 0), R(0, 0)));
      EXPECT_NEAR(pitch, tip_angle(hull ? 0.001 : 0.0), 0.0015) << "scale " << s << (hull ? " hull" : " box");
    }
  }
}

// ---- the mesh robot --------------------------------------------------------------------------

struct MeshRobot {
  fs::path ws;      // the package path
  fs::path urdf;    // ws/src/meshbot/urdf/meshbot.urdf
  fs::path meshes;  // ws/src/meshbot/meshes
};

MeshRobot make_mesh_robot(const std::string& name) {
  const fs::path dir = fresh_dir(name);
  const auto r =
      testing::run_shell("/usr/bin/python3 " + kSource + "/tests/sim/fixtures/make_mesh_robot.py " + dir.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return {dir / "ws", dir / "ws" / "src" / "meshbot" / "urdf" / "meshbot.urdf",
          dir / "ws" / "src" / "meshbot" / "meshes"};
}

TEST(MeshRobot, LoadsWithWheelCylindersFittedToTheColladaWheelAndItsColours) {
  const MeshRobot robot = make_mesh_robot("mesh_robot_load");
  const RobotModel m = load_urdf(robot.urdf.string(), package_path_from({robot.ws.string()}, nullptr, nullptr));
  // wheel.dae: a 32-gon of radius 6 cm, 3 cm wide, <unit meter="0.01">: r = 0.06 m, b = 0.275 m as
  // diffbot (its vertices at 0 and 90 degrees reach the full radius both ways).
  const WheelJoints w = find_wheels(m, "left_wheel_joint", "right_wheel_joint");
  EXPECT_NEAR(w.geometry.wheel_radius_m, 0.06, 1e-6);
  EXPECT_NEAR(w.geometry.half_track_m, 0.275, 1e-12);
  const LinkModel& left = m.links[m.find_link("left_wheel")];
  ASSERT_EQ(left.collisions.size(), 1u);
  EXPECT_EQ(left.collisions[0].geometry.kind, Geometry::Kind::kCylinder);
  EXPECT_NEAR(left.collisions[0].geometry.length_m, 0.03, 1e-6);
  EXPECT_EQ(left.collisions[0].fitted_from_mesh, (robot.meshes / "wheel.dae").string());
  // The fitted cylinder's z is the axle (y).
  EXPECT_NEAR(std::abs((left.collisions[0].origin.linear() * Eigen::Vector3d::UnitZ()).y()), 1.0, 1e-12);
  // The visual keeps the mesh; with no URDF material it takes the file's yellow.
  EXPECT_EQ(left.visuals[0].geometry.kind, Geometry::Kind::kMesh);
  EXPECT_NEAR((left.visuals[0].rgba - Eigen::Vector4f(0.9f, 0.85f, 0.1f, 1.0f)).norm(), 0.0f, 1e-6f);
  // The chassis: binary STL in mm at scale 0.001, a 0.40 x 0.46 x 0.08 m deck; the URDF colour.
  const VisualElement& deck = m.links[0].visuals[0];
  expect_box(deck.geometry.mesh->bounds(deck.geometry.mesh_scale), {-0.2, -0.23, -0.04}, {0.2, 0.23, 0.04});
  EXPECT_NEAR((deck.rgba - Eigen::Vector4f(0.55f, 0.35f, 0.15f, 1.0f)).norm(), 0.0f, 1e-6f);
  EXPECT_EQ(m.links[0].collisions[0].geometry.kind, Geometry::Kind::kMesh);  // the chassis keeps its hull
  const std::vector<Caster> casters = detect_casters(m, w);
  ASSERT_EQ(casters.size(), 1u);
  EXPECT_EQ(m.links[casters[0].link].name, "caster");
}

// The rows of trajectory.csv: t, x, y, theta (the first four columns).
std::vector<std::array<double, 4>> trajectory(const fs::path& dir) {
  const testing::CsvColumns c = testing::csv_columns(read_text(dir / "trajectory.csv"));
  std::vector<std::array<double, 4>> rows;
  for (std::size_t i = 0; i < c.at("t").size(); ++i) rows.push_back({c.at("t")[i], c.at("x")[i], c.at("y")[i], c.at("theta")[i]});
  return rows;
}

TEST(MeshRobot, DrivesStraightWithinOnePercentOfTheKinematicsWithAHullOrABoxChassis) {
  // As diffbot (tests/sim/physics_kinematics_test.cpp): both wheels at 5 rad/s, r w t =
  // 0.06 * 5 * t m along x. The last row is the pose at t = 9.99 s: 2.997 m.
  const MeshRobot robot = make_mesh_robot("mesh_robot_straight");
  for (const std::string collision : {"hull", "box"}) {
    const fs::path out = fresh_dir("mesh_robot_straight_" + collision);
    const auto r =
        run_cli("run " + kSource + "/scenarios/open_loop_straight.yaml --quiet --out " + out.string() +
                " --set robot.urdf=" + robot.urdf.string() + " --set robot.package_path=[" + robot.ws.string() + "]" +
                " --set physics.mesh_collision=" + collision);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto last = trajectory(out).back();
    const double expected = 0.06 * 5.0 * last[0];
    EXPECT_NEAR(last[1], expected, 0.01 * expected) << collision;
    EXPECT_LT(std::abs(last[2]), 0.01) << collision;
    EXPECT_LT(std::abs(last[3]), 0.01) << collision;
  }
}

TEST(MeshRobot, SpinsAtTheKinematicYawRateWithinTwoPercentFoundThroughTheEnvironment) {
  // -5 / +5 rad/s: omega = r (wr - wl) / (2 b) = 0.06 * 10 / 0.55 = 1.0909 rad/s, measured over
  // t > 2 s as for diffbot. The package is found through TRACKBENCH_PACKAGE_PATH this time.
  const MeshRobot robot = make_mesh_robot("mesh_robot_spin");
  const fs::path out = fresh_dir("mesh_robot_spin_out");
  const auto r = run_cli("run " + kSource + "/scenarios/open_loop_spin.yaml --quiet --out " + out.string() +
                             " --set robot.urdf=" + robot.urdf.string(),
                         "TRACKBENCH_PACKAGE_PATH=" + robot.ws.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rows = trajectory(out);
  double turned = 0.0, drift = 0.0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (rows[i][0] > 2.0) turned += wrap_angle(rows[i][3] - rows[i - 1][3]);
    drift = std::max(drift, std::hypot(rows[i][1], rows[i][2]));
  }
  const double expected = 0.06 * 10.0 / (2.0 * 0.275);
  EXPECT_NEAR(turned / (rows.back()[0] - 2.0), expected, 0.02 * expected);
  EXPECT_LT(drift, 0.01);
  // The resolved scenario says the wheels' meshes became cylinders, and where the package was.
  const std::string resolved = read_text(out / "scenario.resolved.yaml");
  EXPECT_NE(resolved.find("link 'left_wheel': its mesh collision is a cylinder fitted about the wheel axis, radius "
                          "0.06 m, length 0.03 m"),
            std::string::npos)
      << resolved;
  EXPECT_NE(resolved.find("package_path: [\"" + robot.ws.string() + "\"]"), std::string::npos) << resolved;
}

TEST(MeshRobot, APackagePathInTheScenarioFileIsRelativeToThatFile) {
  const MeshRobot robot = make_mesh_robot("mesh_robot_relative");
  const fs::path dir = robot.ws.parent_path();
  const std::string scenario = write_text(
      dir / "s.yaml", "duration_s: 0.1\nrobot: {urdf: ws/src/meshbot/urdf/meshbot.urdf, package_path: [ws]}\n");
  const auto r = run_cli("run " + scenario + " --quiet --out " + (dir / "out").string(),
                         "ROS_PACKAGE_PATH= TRACKBENCH_PACKAGE_PATH=");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(read_text(dir / "out" / "scenario.resolved.yaml").find("package_path: [\"" + robot.ws.string() + "\"]\n"),
            std::string::npos);
}

// ---- bad meshes through the CLI --------------------------------------------------------------

// The line of the URDF that holds `text` (1-based).
int line_of(const fs::path& file, const std::string& text) {
  std::istringstream in(read_text(file));
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (line.find(text) != std::string::npos) return n;
  }
  return 0;
}

// Runs the straight scenario on the robot into OUT (which must not appear) and returns the output.
testing::CliResult run_refused(const MeshRobot& robot, const fs::path& out, const std::string& env = "") {
  return run_cli("run " + kSource + "/scenarios/open_loop_straight.yaml --quiet --out " + out.string() +
                     " --set robot.urdf=" + robot.urdf.string() +
                     (env.empty() ? " --set robot.package_path=[" + robot.ws.string() + "]" : ""),
                 env);
}

// What a refused chassis collision mesh says: the URDF line of its <mesh>, the link, the URI.
std::string chassis_error(const MeshRobot& robot, const std::string& what) {
  return robot.urdf.string() + ":" + std::to_string(line_of(robot.urdf, "meshes/chassis.stl\"")) +
         ": link 'base_link' collision 0: mesh 'package://meshbot_description/meshes/chassis.stl': " + what + "\n";
}

TEST(MeshRobotBadInput, AMissingMeshIsOneLineNamingTheResolvedFile) {
  const MeshRobot robot = make_mesh_robot("mesh_bad_missing");
  fs::remove(robot.meshes / "chassis.stl");
  const fs::path out = robot.ws.parent_path() / "out";
  const auto r = run_refused(robot, out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, chassis_error(robot, (robot.meshes / "chassis.stl").string() + ": no such file"));
  EXPECT_FALSE(fs::exists(out));
}

TEST(MeshRobotBadInput, AnUnreadableMeshIsOneLineWithTheSystemsReason) {
  // Root reads any mode, so the file is one no read succeeds on: /proc/self/mem, through a link.
  const MeshRobot robot = make_mesh_robot("mesh_bad_unreadable");
  fs::remove(robot.meshes / "chassis.stl");
  fs::create_symlink("/proc/self/mem", robot.meshes / "chassis.stl");
  const fs::path out = robot.ws.parent_path() / "out";
  const auto r = run_refused(robot, out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output,
            chassis_error(robot, (robot.meshes / "chassis.stl").string() + ": cannot be read (Input/output error)"));
  EXPECT_FALSE(fs::exists(out));
}

TEST(MeshRobotBadInput, AMeshWithoutTrianglesIsOneLine) {
  const MeshRobot robot = make_mesh_robot("mesh_bad_empty");
  write_text(robot.meshes / "chassis.stl", "solid chassis\nendsolid chassis\n");
  const fs::path out = robot.ws.parent_path() / "out";
  const auto r = run_refused(robot, out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, chassis_error(robot, (robot.meshes / "chassis.stl").string() + ": has no triangles"));
  EXPECT_FALSE(fs::exists(out));
}

TEST(MeshRobotBadInput, AnUnresolvedPackageSaysWhereItLooked) {
  const MeshRobot robot = make_mesh_robot("mesh_bad_package");
  const fs::path out = robot.ws.parent_path() / "out";
  const fs::path elsewhere = robot.ws.parent_path() / "elsewhere";
  fs::create_directories(elsewhere);
  const auto r = run_refused(robot, out, "ROS_PACKAGE_PATH= TRACKBENCH_PACKAGE_PATH=" + elsewhere.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, chassis_error(robot,
                                    "no package 'meshbot_description' in the package path: looked for a "
                                    "folder 'meshbot_description' or a package.xml named "
                                    "'meshbot_description' up to 3 levels below " +
                                        elsewhere.string() + " (TRACKBENCH_PACKAGE_PATH)"));
  EXPECT_FALSE(fs::exists(out));
}

TEST(MeshRobotBadInput, AGarbageColladaFileIsOneLineWithTheLineOfItsXmlError) {
  // The wheels' file: its first use is the left wheel's visual. The COLLADA pre-scan
  // (sim/collada_guard.h) reads it before assimp does.
  const MeshRobot robot = make_mesh_robot("mesh_bad_garbage");
  write_text(robot.meshes / "wheel.dae", "this is not COLLADA\n");
  const fs::path out = robot.ws.parent_path() / "out";
  const auto r = run_refused(robot, out);
  EXPECT_EQ(r.exit_code, 2);
  const int line =
      line_of(robot.urdf, "<collision><geometry><mesh filename=\"package://meshbot_description/meshes/wheel");
  EXPECT_EQ(r.output, robot.urdf.string() + ":" + std::to_string(line) +
                          ": link 'left_wheel' collision 0: mesh 'package://meshbot_description/meshes/wheel.dae': " +
                          (robot.meshes / "wheel.dae").string() +
                          ": line 1: not well-formed XML (syntax error)\n");
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace trackbench
