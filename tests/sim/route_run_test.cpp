// Routes through the command line (issue 11, paths): the L-shaped route of a CSV file driven by
// every tracking controller to its stop, the metrics that say so, and the bad waypoint files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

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


TEST(RouteRun, EveryControllerDrivesTheLShapedRouteToItsStopAndTheMetricsSaySo) {
  const auto dir = fresh_dir("route_l");
  const auto r = run_cli("compare " + kScenarios + "route_l.yaml --quiet --no-plots --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Cross-track bounds: measured 0.209 m for polar (it chases the reference point and cuts the
  // corner, trailing it by about 1.4 m), 0.034 to 0.054 m for the others.
  const std::vector<std::pair<std::string, double>> runs = {
      {"polar", 0.25}, {"lqr_tracking", 0.07}, {"kanayama", 0.07}, {"pure_pursuit", 0.07}};
  for (const auto& [run, cross_bound] : runs) {
    const std::string json = read_text(dir / run / "metrics.json");
    EXPECT_NEAR(json_number(json, "route_end_s"), 14.1513135, 1e-6) << run;
    EXPECT_EQ(json_number(json, "route_complete"), 1.0) << run << "\n" << json;
    EXPECT_LT(json_number(json, "goal_distance_m"), 0.05) << run;
    // Within 5 cm of the end no earlier than the reference is (5 cm short of it at 13.70 s), less a tick or two, and
    // before the run's 40 s are over (polar, trailing, at 30.2 s).
    EXPECT_GT(json_number(json, "goal_reached_s"), 13.4) << run;
    EXPECT_LT(json_number(json, "goal_reached_s"), 39.0) << run;
    EXPECT_LT(json_number(json, "max_cross_track_m"), cross_bound) << run;
  }
}

TEST(RouteRun, ARunThatEndsBeforeTheRouteDoesIsNotComplete) {
  const auto dir = fresh_dir("route_short");
  const auto r = run_cli("run " + kScenarios + "route_l.yaml --entry kanayama --set duration_s=8 --quiet --out " +
                         dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string json = read_text(dir / "metrics.json");
  EXPECT_EQ(json_number(json, "route_complete"), 0.0) << json;
  EXPECT_TRUE(std::isnan(json_number(json, "goal_reached_s"))) << json;
  EXPECT_GT(json_number(json, "goal_distance_m"), 1.0) << json;
  // A path without an end has no route metrics.
  const auto circle = fresh_dir("route_circle");
  const auto c = run_cli("run " + kScenarios + "default.yaml --set duration_s=1 --quiet --out " + circle.string());
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const std::string cj = read_text(circle / "metrics.json");
  EXPECT_NE(cj.find("\"route_complete\": null"), std::string::npos) << cj;
}

TEST(RouteRun, TheResolvedScenarioHoldsTheWaypointsAndRepeatsTheRunByteForByte) {
  const auto dir = fresh_dir("route_resolved");
  const auto a = run_cli("run " + kScenarios + "route_l.yaml --entry polar --set duration_s=3 --quiet --out " +
                         (dir / "a").string());
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const std::string resolved = read_text(dir / "a" / "scenario.resolved.yaml");
  EXPECT_NE(resolved.find("points: [[0, 0, 0], [2, 0, 0.5], [2, 2, 0]]"), std::string::npos) << resolved;
  const auto b = run_cli("run " + (dir / "a" / "scenario.resolved.yaml").string() + " --quiet --out " + (dir / "b").string());
  ASSERT_EQ(b.exit_code, 0) << b.output;
  EXPECT_EQ(read_text(dir / "a" / "trajectory.csv"), read_text(dir / "b" / "trajectory.csv"));
}

struct BadRoute {
  std::string name, csv, expected;  // expected: the message after "FILE:"
};

TEST(RouteRun, BadWaypointFilesAreOneLineErrorsNamingTheFileAndLine) {
  const std::vector<BadRoute> cases = {
      {"one_point", "x_m,y_m\n0,0\n", "2: expected at least 2 waypoints, got 1"},
      {"duplicate", "x_m,y_m\n0,0\n1,0\n1,0\n2,1\n", "4: x_m, y_m: waypoint 2 repeats the one before it"},
      {"nan", "x_m,y_m\n0,0\n1,nan\n", "3: y_m: expected a finite number, got 'nan'"},
      {"text", "x_m,y_m\n0,0\n1,abc\n", "3: y_m: expected a finite number, got 'abc'"},
      {"unknown_column", "x_m,y_m,radius\n0,0,1\n", "1: unknown column 'radius' (known: x_m, y_m, radius_m)"},
      {"no_y", "x_m,r\n", "1: unknown column 'r' (known: x_m, y_m, radius_m)"},
      {"short_row", "x_m,y_m\n0,0\n1\n", "3: expected 2 fields as in the header, got 1"},
      {"negative_radius", "x_m,y_m,radius_m\n0,0,0\n1,0,-1\n", "3: radius_m: a corner radius must be >= 0, got '-1'"},
  };
  for (const BadRoute& c : cases) {
    const auto dir = fresh_dir("route_bad_" + c.name);
    const std::string csv = write_text(dir / "route.csv", c.csv);
    const std::string scenario =
        write_text(dir / "s.yaml", "duration_s: 1\nreference:\n  type: route\n  file: route.csv\n");
    const auto r = run_cli("run " + scenario + " --quiet --out " + (dir / "out").string());
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.output;
    EXPECT_EQ(r.output, fs::canonical(csv).string() + ":" + c.expected + "\n") << c.name;
    EXPECT_FALSE(fs::exists(dir / "out")) << c.name;
  }
  // The geometry is checked too, and a missing file or two sources are scenario errors.
  const auto dir = fresh_dir("route_bad_geometry");
  write_text(dir / "tight.csv", "x_m,y_m,radius_m\n0,0,0\n1,0,0.8\n1,1,0.8\n2,1,0\n");
  const std::string tight = write_text(dir / "s.yaml", "duration_s: 1\nreference:\n  type: route\n  file: tight.csv\n");
  auto r = run_cli("run " + tight + " --quiet --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, tight + ":3: reference.points: waypoints 1 and 2: their corner arcs need 1.6 m of the 1 m edge "
                              "between them; make the radii smaller\n");
  const std::string missing = write_text(dir / "m.yaml", "duration_s: 1\nreference:\n  type: route\n  file: nope.csv\n");
  r = run_cli("run " + missing + " --quiet --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output.rfind(missing + ":4: reference.file: no such file 'nope.csv'", 0), 0u) << r.output;
  const std::string both = write_text(
      dir / "b.yaml", "duration_s: 1\nreference:\n  type: route\n  points: [[0, 0], [1, 0]]\n  file: tight.csv\n");
  r = run_cli("run " + both + " --quiet --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, both + ":5: reference.file: give the waypoints as points or file, not both\n");
  const std::string none = write_text(dir / "n.yaml", "duration_s: 1\nreference: {type: route}\n");
  r = run_cli("run " + none + " --quiet --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, none + ":2: reference.points: give the route as points, file or segments\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
}  // namespace trackbench
