// Limits that docs/outputs.md states and that did not hold (issue 19, items 3 and 6), through the
// command line where a user meets them: each refusal is one line naming the file, line and key,
// exit code 2, and nothing written; what is inside a limit runs.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_helpers.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::fresh_dir;
using testing::read_text;
using testing::write_text;

using trackbench::testing::kSource;

// `trackbench run s.yaml` in `dir`, its outputs in dir/out.
CliResult run_in(const fs::path& dir, const std::string& args = "run s.yaml --out out --quiet") {
  return testing::run_shell("cd '" + dir.string() + "' && timeout -s KILL 300 " + trackbench::testing::built(TRACKBENCH_EXE) + " " +
                            args);
}

// The scenario `text` in a fresh folder, run; expects one line starting `start`, exit 2, no output.
void expect_refused(const std::string& name, const std::string& text, const std::string& start) {
  const auto dir = fresh_dir("limits_hold_" + name);
  write_text(dir / "s.yaml", text);
  const CliResult r = run_in(dir);
  EXPECT_EQ(r.exit_code, 2) << name << ": " << r.output;
  EXPECT_EQ(r.output.rfind(start, 0), 0u) << name << ": " << r.output;
  EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << name << ": not one line: " << r.output;
  EXPECT_FALSE(fs::exists(dir / "out")) << name;
}

void expect_completed(const std::string& name, const std::string& text) {
  const auto dir = fresh_dir("limits_hold_" + name);
  write_text(dir / "s.yaml", text);
  const CliResult r = run_in(dir);
  EXPECT_EQ(r.exit_code, 0) << name << ": " << r.output;
  EXPECT_NE(read_text(dir / "out" / "metrics.json").find("\"status\": \"completed\""), std::string::npos) << name;
}

// ---- item 3: route waypoints and the start within 10 km ----------------------------------------

TEST(BadInputLimitsHold, RouteWaypointsBeyondTenKilometresAreRefusedNamingTheKey) {
  // Before: completed, exit 0, a reference 1e300 m away.
  expect_refused(
      "route_points", "duration_s: 1\nreference:\n  type: route\n  points: [[0, 0], [1e300, 0]]\n",
      "s.yaml:4: reference.points: expected a list of lists of numbers (N rows of M numbers, each in [-10000, 10000]), "
      "got [[0, 0], [1e+300, 0]]");
  // The edge itself is inside.
  expect_completed("route_points_edge",
                   "duration_s: 0.05\nreference:\n  type: route\n  points: [[0, 0], [10000, 0]]\n");
}

TEST(BadInputLimitsHold, ARouteCsvRowBeyondTenKilometresNamesTheFileLineAndColumn) {
  const auto dir = fresh_dir("limits_hold_route_csv");
  write_text(dir / "r.csv", "x_m,y_m\n0,0\n1e300,0\n");
  write_text(dir / "s.yaml", "duration_s: 1\nreference: {type: route, file: r.csv}\n");
  const CliResult r = run_in(dir);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, (dir / "r.csv").string() +
                          ":3: x_m: expected a number in [-10000, 10000] (10 km of the origin), got '1e300'\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(BadInputLimitsHold, RouteSegmentsThatLeaveTheWorldAndAFarStartAreRefused) {
  expect_refused("route_segments", "duration_s: 1\nreference:\n  type: route\n  segments: [[1e300, 0]]\n",
                 "s.yaml:4: reference.segments: segment 0 reaches (1e+300, 0), beyond 10000 m of the origin "
                 "(kMaxWorldCoordinate_m)\n");
  // A segment that starts inside and runs out past the edge is refused at the segment that does.
  expect_refused("route_segments_out", "duration_s: 1\nreference:\n  type: route\n  segments: [[5000, 0], [5001, 0]]\n",
                 "s.yaml:4: reference.segments: segment 1 reaches (");
  expect_refused("route_start",
                 "duration_s: 1\nreference:\n  type: route\n  segments: [[1, 0]]\n  start: [1e300, 0, 0]\n",
                 "s.yaml:5: reference.start: expected a list of numbers (3 numbers, each in [-10000, 10000]), got "
                 "[1e+300, 0, 0]\n");
}

TEST(BadInputLimitsHold, WaypointsThatDoubleBackAreRefusedAtLoadNamingThePoint) {
  // Before: loaded, then "the robot's state went non-finite at tick 0: x_ref = nan", exit 4.
  expect_refused("waypoints_back",
                 "duration_s: 1\nreference:\n  type: waypoints\n  points: [[0, 0], [1, 0], [0, 0], [1, 0]]\n",
                 "s.yaml:4: reference.points: waypoint 0 at [0, 0] turns the path back along the line it came on");
  // A point off the line is a corner the spline rounds: it runs.
  expect_completed("waypoints_corner",
                   "duration_s: 0.05\nreference:\n  type: waypoints\n  points: [[0, 0], [1, 0], [0, 0.5]]\n");
}

// ---- item 3: physics that only made numbers -----------------------------------------------------

TEST(BadInputLimitsHold, GravityAPushAndAPayloadPositionAreBoundedAtLoad) {
  expect_refused("gravity", "duration_s: 1\nphysics: {gravity_mps2: 1e300}\n",
                 "s.yaml:2: physics.gravity_mps2: expected a number (in (0, 100]), got 1e+300\n");
  expect_refused("push", "duration_s: 1\ndisturbance: {push_duration_s: 0.1, push_force_N: [1e300, 0]}\n",
                 "s.yaml:2: disturbance.push_force_N: expected a list of numbers (2 numbers, each in [-1000, 1000]), "
                 "got [1e+300, 0]\n");
  // Before: "controller 'polar' returned a non-finite command" at tick 0, exit 4.
  expect_refused("payload", "duration_s: 1\nplant: {payload_mass_kg: 1, payload_position_m: [1e300, 0, 0]}\n",
                 "s.yaml:2: plant.payload_position_m: expected a list of numbers (3 numbers, each in [-2, 2]), got "
                 "[1e+300, 0, 0]\n");
  // At each limit the run completes.
  expect_completed("physics_edges",
                   "duration_s: 0.05\nphysics: {gravity_mps2: 100}\n"
                   "disturbance: {push_duration_s: 0.02, push_force_N: [1000, -1000]}\n"
                   "plant: {payload_mass_kg: 100, payload_position_m: [2, -2, 2]}\n");
}

// ---- item 3: the box limit is reachable ---------------------------------------------------------

// `count` boxes with every key written (the most YAML nodes a box takes), in rows 1 m apart
// starting 2 m in front of the robot.
std::string boxes_scenario(int count) {
  std::string text = "duration_s: 0.02\nground:\n  boxes:\n";
  for (int i = 0; i < count; ++i)
    text += "    - {size_m: [0.1, 0.1, 0.01], position_m: [" + std::to_string(2 + i % 50) + ", " +
            std::to_string(i / 50) + "], yaw_rad: 0, friction: 1}\n";
  return text;
}

TEST(BadInputLimitsHold, TheStatedBoxLimitIsReachableAndOneMoreIsRefused) {
  // Before: 1,000 boxes were documented, but about 830 hit the 10,000-node limit first.
  expect_completed("boxes_500", boxes_scenario(500));
  expect_refused("boxes_501", boxes_scenario(501), "s.yaml:4: ground.boxes: expected at most 500 items, got 501\n");
}

// ---- item 6 --------------------------------------------------------------------------------------

TEST(BadInputLimitsHold, ASubnormalInARouteCsvIsAFiniteNumber) {
  // Before: "y_m: expected a finite number, got '4e-320'".
  const auto dir = fresh_dir("limits_hold_subnormal");
  write_text(dir / "r.csv", "x_m,y_m\n0,0\n1,4e-320\n");
  write_text(dir / "s.yaml", "duration_s: 0.05\nreference: {type: route, file: r.csv}\n");
  const CliResult r = run_in(dir);
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST(BadInputLimitsHold, APercentEscapedNulCannotDisguiseAMeshsFormat) {
  // file://.../m.stl%00.obj passed as an OBJ by its name and opened m.stl: the name ends at the NUL.
  const auto dir = fresh_dir("limits_hold_mesh_nul");
  write_text(dir / "m.stl",
             "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0.1 0 0\nvertex 0 0.1 0\nendloop\n"
             "endfacet\nendsolid t\n");
  std::string urdf = read_text(kSource + "/models/diffbot.urdf");
  const std::string box = "<geometry><box size=\"0.40 0.46 0.08\"/></geometry>";
  const auto at = urdf.find(box);
  ASSERT_NE(at, std::string::npos);
  urdf.replace(at, box.size(), "<geometry><mesh filename=\"file://" + dir.string() + "/m.stl%00.obj\"/></geometry>");
  write_text(dir / "r.urdf", urdf);
  write_text(dir / "s.yaml", "duration_s: 0.05\nrobot: {urdf: r.urdf}\n");
  const CliResult r = run_in(dir);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("a file:// URI that decodes to a NUL byte (%00) names no file"), std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(BadInputLimitsHold, AWholeNumberIsWrittenAsAnIntegerInEveryOutput) {
  // 100,000 control ticks: 1e+05 in metrics.json and comparison.md before.
  const auto dir = fresh_dir("limits_hold_integers");
  write_text(dir / "s.yaml",
             "duration_s: 100\ncontrol: {period_s: 0.001}\nplant: {model: kinematic}\n"
             "compare:\n  - {name: a}\n  - {name: b, initial_pose: {y: 0.1}}\n");
  CliResult r = run_in(dir, "run s.yaml --entry a --out one --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(read_text(dir / "one" / "metrics.json").find("\"control_ticks\": 100000"), std::string::npos);
  r = run_in(dir, "compare s.yaml --out cmp --quiet --no-plots --no-report");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string md = read_text(dir / "cmp" / "comparison.md"), csv = read_text(dir / "cmp" / "comparison.csv");
  EXPECT_EQ(md.find("e+05"), std::string::npos) << md;
  EXPECT_NE(md.find("100000"), std::string::npos) << md;
  EXPECT_EQ(csv.find("e+05"), std::string::npos) << csv;
  EXPECT_NE(csv.find("100000"), std::string::npos) << csv;
}

}  // namespace
}  // namespace trackbench
