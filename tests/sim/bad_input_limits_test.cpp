// Bad input that used to get through (issue 13, items 6, 10, 11, 12 and 13), through the command
// line where a user meets it: each is one line naming the file, line and key (or the argument),
// exit code 2, and nothing written.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>

#include "cli_helpers.h"
#include "core/motor_model.h"
#include "core/params.h"
#include "sim/robot_model.h"
#include "sim/scenario.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::fresh_dir;
using testing::read_text;
using testing::run_cli;
using testing::write_text;

using trackbench::testing::kSource;

// `trackbench ARGS` with `dir` as the working folder (where the default runs/<name> goes), and
// killed after `limit_s`: the old renderer never returned, and a test must end to fail.
CliResult run_in(const fs::path& dir, const std::string& args, int limit_s = 120) {
  return testing::run_shell("cd '" + dir.string() + "' && timeout -s KILL " + std::to_string(limit_s) + " " +
                            trackbench::testing::built(TRACKBENCH_EXE) + " " + args);
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The one entry of a folder that a refused run must leave as it found it: the scenario file.
bool holds_only(const fs::path& dir, const std::string& name) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename() != name) return false;
  return true;
}

// ---- item 6: positions far from the origin ----------------------------------------------------

TEST(BadInputLimits, APositionFarBeyondTheWorldIsRefusedAtLoadInsteadOfHangingTheRenderer) {
  // Before: the run started, and its first frame never came back (the grid loop could not get
  // past 2^53 m). Now refused at load, in well under a second.
  const auto dir = fresh_dir("far_pose");
  const std::string path = write_text(dir / "s.yaml", "duration_s: 1\ninitial_pose: {x: 1e20, y: 0}\n");
  const auto start = std::chrono::steady_clock::now();
  const auto r = run_in(dir, "run s.yaml --frames --quiet", 60);
  EXPECT_LT(seconds_since(start), 20.0);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "s.yaml:2: initial_pose.x: expected a number (in [-10000, 10000]), got 1e+20\n");
  EXPECT_TRUE(holds_only(dir, "s.yaml"));
  // A fixed camera at 1e308, the other case.
  write_text(dir / "s.yaml", "duration_s: 1\nrender:\n  camera: fixed\n  camera_position: [1e308, 0, 1]\n");
  const auto c = run_in(dir, "run s.yaml --frames --quiet", 60);
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_EQ(c.output, "s.yaml:4: render.camera_position: expected a list of numbers (3 numbers, each in [-10000, "
                      "10000]), got [1e+308, 0, 1]\n");
  EXPECT_TRUE(holds_only(dir, "s.yaml"));
}

TEST(BadInputLimits, ARunAtTheEdgeOfTheWorldRendersItsFramesAndEnds) {
  // At the bound (10 km out, a path from there to the reference circle at the origin, so the
  // top view is 10 km wide): the frames are drawn, with grid lines 10 m apart, and the run ends.
  const auto dir = fresh_dir("edge_pose");
  const std::string path = write_text(dir / "s.yaml", "duration_s: 0.2\ninitial_pose: {x: 10000, y: -10000}\n"
                                                      "render: {every_s: 0.1, width: 160, height: 120}\n");
  const auto r = run_in(dir, "run s.yaml --frames --quiet --out out", 120);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "out" / "frames" / "frame_000002.png"));
  EXPECT_TRUE(fs::exists(dir / "out" / "trajectory.png"));
}

// ---- item 10: URDF errors with a line and what was found; the top level; CLI11 ------------------

std::string robot_with_base_mass(const std::string& mass) {
  // The base link's <mass> is on line 4.
  return "<?xml version=\"1.0\"?>\n<robot name=\"t\">\n  <link name=\"base_link\">\n"
         "    <inertial><mass value=\"" + mass + "\"/>"
         "<inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial>\n"
         "  </link>\n</robot>\n";
}

TEST(BadInputLimits, AUrdfMassThatIsNotANumberSaysWhatWasWrittenAndOnWhichLine) {
  // Before, "abc", "nan" and "inf" all said "mass must be > 0, got 0.000000", with no line.
  const auto dir = fresh_dir("urdf_mass");
  const std::string scenario = write_text(dir / "s.yaml", "duration_s: 0.01\nrobot: {urdf: r.urdf}\n");
  const std::string urdf = (dir / "r.urdf").string();
  const std::pair<const char*, std::string> cases[] = {
      {"abc", "mass value 'abc' is not a number"},
      {"nan", "mass value 'nan' is not a finite number"},
      {"inf", "mass value 'inf' is not a finite number"},
      {"1e999", "mass value '1e999' is not a finite number"},
      {"-2", "mass must be > 0, got '-2'"},
  };
  for (const auto& [mass, what] : cases) {
    write_text(urdf, robot_with_base_mass(mass));
    const auto r = run_cli("run " + scenario + " --quiet --out " + (dir / "out").string());
    EXPECT_EQ(r.exit_code, 2) << mass;
    EXPECT_EQ(r.output, urdf + ":4: link 'base_link': " + what + "\n") << mass;
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(BadInputLimits, AUrdfGeometryNumberThatIsNotFiniteNamesTheAttributeInsteadOfLosingTheCollision) {
  // radius="nan" on the left wheel's collision (diffbot.urdf line 62): urdfdom dropped the
  // collision without a word, and the scenario said the wheel "needs a cylinder or sphere
  // collision".
  const auto dir = fresh_dir("urdf_radius");
  const std::string scenario = write_text(dir / "s.yaml", "duration_s: 0.01\nrobot: {urdf: r.urdf}\n");
  std::string text = read_text(kSource + "/models/diffbot.urdf");
  const std::string radius = "<cylinder radius=\"0.06\" length=\"0.03\"/>";
  const auto visual = text.find(radius);
  ASSERT_NE(visual, std::string::npos);
  text.replace(text.find(radius, visual + 1), radius.size(), "<cylinder radius=\"nan\" length=\"0.03\"/>");
  const std::string urdf = write_text(dir / "r.urdf", text);
  const auto r = run_cli("run " + scenario + " --quiet --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, urdf + ":62: link 'left_wheel': collision 0: cylinder radius 'nan' is not a finite number\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(BadInputLimits, AUrdfThatUrdfdomRefusesNamesTheLineOfTheElementAtFault) {
  const auto dir = fresh_dir("urdf_ghost");
  const std::string scenario = write_text(dir / "s.yaml", "duration_s: 0.01\nrobot: {urdf: r.urdf}\n");
  const std::string urdf = write_text(
      dir / "r.urdf",
      "<robot name=\"t\">\n"
      "  <link name=\"a\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" "
      "izz=\"1\"/></inertial></link>\n"
      "  <joint name=\"j\" type=\"fixed\">\n    <parent link=\"a\"/><child link=\"ghost\"/>\n  </joint>\n</robot>\n");
  const auto r = run_cli("run " + scenario + " --quiet --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  // urdfdom's own words follow; the line is the <joint>'s, which it names.
  EXPECT_EQ(r.output.rfind(urdf + ":3: not a valid URDF: ", 0), 0u) << r.output;
  EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(BadInputLimits, AUrdfInertiaThatIsNotPositiveDefiniteNamesItsLineAndValues) {
  const auto dir = fresh_dir("urdf_inertia");
  const std::string scenario = write_text(dir / "s.yaml", "duration_s: 0.01\nrobot: {urdf: r.urdf}\n");
  std::string text = robot_with_base_mass("2");
  text.replace(text.find("ixx=\"0.1\""), 9, "ixx=\"-0.1\"");
  const std::string urdf = write_text(dir / "r.urdf", text);
  const auto r = run_cli("run " + scenario + " --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, urdf + ":4: link 'base_link': inertia must be positive definite, got ixx=\"-0.1\" ixy=\"0\" "
                             "ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"\n");
}

TEST(BadInputLimits, AScenarioWhoseTopLevelIsNotAMappingNamesTheLine) {
  const auto dir = fresh_dir("top_list");
  const std::string path = write_text(dir / "s.yaml", "# a list, not a scenario\n- duration_s: 1\n- seed: 2\n");
  const auto r = run_in(dir, "run s.yaml --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "s.yaml:2: (top level): expected a mapping of sections (duration_s: ..., controller: {...}), "
                      "got a list\n");
  EXPECT_TRUE(holds_only(dir, "s.yaml"));
}

TEST(BadInputLimits, ACommandLineErrorIsOneLineWithExitCode2AndHelpStillWorks) {
  // CLI11's own report was two lines ("... Run with --help for more information.").
  auto r = run_cli("run");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "trackbench: scenario is required (see trackbench run --help)\n");
  r = run_cli("compare x.yaml --jobs 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "trackbench: --jobs: Value 0 not in range 1 to 256 (see trackbench compare --help)\n");
  r = run_cli("fly");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "trackbench: A subcommand is required (see trackbench --help)\n");
  r = run_cli("run --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("--out"), std::string::npos);
  r = run_cli("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.output, "trackbench 0.1.0\n");
}

// ---- item 11: exit code 2, one line, nothing created ----------------------------------------------

TEST(BadInputLimits, AMotorModelThatCannotBeReadIsBadInputNotAnInternalError) {
  // /proc/self/mem is a regular file that no read succeeds on: it was exit 1, "basic_filebuf::
  // underflow error reading the file".
  const auto dir = fresh_dir("motor_unreadable");
  write_text(dir / "s.yaml", "duration_s: 0.01\n");
  const auto r = run_in(dir, "run s.yaml --quiet --set motor.model=/proc/self/mem");
  EXPECT_EQ(r.exit_code, 2);
  // The path as resolved: /proc/self is the process's own /proc/PID.
  EXPECT_EQ(r.output.rfind("/proc/", 0), 0u) << r.output;
  const std::string tail = "/mem: cannot be read (Input/output error)\n";
  ASSERT_GE(r.output.size(), tail.size());
  EXPECT_EQ(r.output.substr(r.output.size() - tail.size()), tail) << r.output;
  EXPECT_TRUE(holds_only(dir, "s.yaml"));
}

TEST(BadInputLimits, ANulByteInANameOrAFileNameIsRefusedAndNoFolderIsCreated) {
  // "a\0b" reached the system as "a": runs/a was created, then writing into it failed (exit 1).
  const auto dir = fresh_dir("nul_name");
  write_text(dir / "s.yaml", "name: \"a\\0b\"\nduration_s: 0.01\n");
  auto r = run_in(dir, "run s.yaml --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "s.yaml:1: name: 'a\\x00b': use letters, digits, '_', '-' and '.' only (it names the output "
                      "folder)\n");
  EXPECT_TRUE(holds_only(dir, "s.yaml"));
  fs::copy_file(kSource + "/models/diffbot.urdf", dir / "r.urdf");
  write_text(dir / "s.yaml", "duration_s: 0.01\nrobot: {urdf: \"r.urdf\\0.txt\"}\n");
  r = run_in(dir, "run s.yaml --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "s.yaml:2: robot.urdf: 'r.urdf\\x00.txt': a file name cannot hold a NUL byte\n");
  EXPECT_FALSE(fs::exists(dir / "runs"));
}

TEST(BadInputLimits, PlotOfAMissingFolderIsBadInputAndCreatesNothing) {
  const auto dir = fresh_dir("plot_missing");
  const auto r = run_in(dir, "plot no_such_run");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "no_such_run: no such folder (trackbench plot takes run folders or one comparison folder)\n");
  EXPECT_TRUE(fs::is_empty(dir));
}

// ---- item 12: a folder holds one run's outputs ---------------------------------------------------

TEST(BadInputLimits, ARerunIntoTheSameFolderLeavesNothingOfTheEarlierRunButTheUsersFiles) {
  const auto dir = fresh_dir("rerun");
  write_text(dir / "s.yaml", "duration_s: 0.2\nrender: {every_s: 0.1, width: 64, height: 48}\n");
  auto r = run_in(dir, "run s.yaml --quiet --out out --frames");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::exists(dir / "out" / "trajectory.csv"));
  ASSERT_TRUE(fs::exists(dir / "out" / "frames" / "frame_000002.png"));
  // What an interrupted or crashed run leaves, and the user's own files.
  write_text(dir / "out" / ".trajectory.csv.tmp", "t\n");
  write_text(dir / "out" / "notes.txt", "mine\n");
  write_text(dir / "out" / "frames" / "mine.png", "mine\n");
  // The second run writes no trajectory and no frames.
  r = run_in(dir, "run s.yaml --quiet --out out --set output.trajectory=false --set duration_s=0.1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out" / "trajectory.csv"));
  EXPECT_FALSE(fs::exists(dir / "out" / ".trajectory.csv.tmp"));
  EXPECT_FALSE(fs::exists(dir / "out" / "trajectory.png"));
  EXPECT_FALSE(fs::exists(dir / "out" / "frames" / "frame_000000.png"));
  EXPECT_NE(read_text(dir / "out" / "metrics.json").find("\"control_ticks\": 10"), std::string::npos);
  EXPECT_EQ(read_text(dir / "out" / "notes.txt"), "mine\n");
  EXPECT_EQ(read_text(dir / "out" / "frames" / "mine.png"), "mine\n");
}

// ---- item 13: size limits -------------------------------------------------------------------------

// An output folder that cannot be made (a file in its way, a place that takes no folder) is bad
// input: one line naming it and why, exit 2.
TEST(BadInputLimits, AnOutputFolderThatCannotBeMadeIsOneLineAndExit2) {
  const auto dir = fresh_dir("bad_out_dir");
  write_text(dir / "file", "");
  const std::string scenario = trackbench::testing::source_dir() + "/scenarios/open_loop_straight.yaml";
  const std::string blocked = (dir / "file" / "run").string();
  CliResult r = run_cli("run " + scenario + " --quiet --set duration_s=0.1 --out " + blocked);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, blocked + ": cannot create the output folder: Not a directory\n");
  r = run_cli("run " + scenario + " --quiet --set duration_s=0.1 --out /proc/self/run");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "/proc/self/run: cannot create the output folder: No such file or directory\n");
}

TEST(BadInputLimits, AScenarioFileAboveTheSizeLimitIsRefusedBeforeItIsParsed) {
  // A 5 MB file of 500k keys parsed for minutes at 600 MB. Just above the limit: refused by its
  // size, before a byte of YAML is read.
  const auto dir = fresh_dir("huge_file");
  std::string text = "duration_s: 0.01\n";
  while (text.size() <= kMaxYamlFileBytes) text += "# padding padding padding padding padding padding padding\n";
  write_text(dir / "s.yaml", text);
  const auto start = std::chrono::steady_clock::now();
  const auto r = run_in(dir, "run s.yaml --quiet");
  EXPECT_LT(seconds_since(start), 20.0);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "s.yaml: " + std::to_string(text.size()) +
                          " bytes is larger than a scenario or motor model file may be (at most 1 MiB; "
                          "docs/outputs.md, Limits)\n");
  EXPECT_TRUE(holds_only(dir, "s.yaml"));
}

TEST(BadInputLimits, AScenarioOfMoreNodesThanTheLimitIsRefusedWhileParsing) {
  // Under the size limit, but more nodes than kMaxYamlNodes: a list of single digits, one node
  // per two bytes, on line 2.
  const auto dir = fresh_dir("many_nodes");
  std::string text = "duration_s: 0.01\ndescription: [0";
  for (std::size_t i = 0; i < kMaxYamlNodes; ++i) text += ",0";
  write_text(dir / "s.yaml", text + "]\n");
  const auto r = run_in(dir, "run s.yaml --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "s.yaml:2: more than " + std::to_string(kMaxYamlNodes) +
                          " YAML nodes (keys, values and lists; a scenario has a few hundred; docs/outputs.md, "
                          "Limits)\n");
  EXPECT_TRUE(holds_only(dir, "s.yaml"));
}

TEST(BadInputLimits, AMotorModelOfHighOrderIsRefusedInTheFileAndInTheScenario) {
  // A 1500 x 1500 G ran for minutes; the bound is kMaxMotorOrder states.
  const int n = kMaxMotorOrder + 1;
  std::string G = "[", H = "[", C = "[";
  for (int i = 0; i < n; ++i) {
    G += std::string(i ? ", " : "") + "[";
    for (int j = 0; j < n; ++j) G += std::string(j ? ", " : "") + (i == j ? "0.5" : "0");
    G += "]";
    H += std::string(i ? ", " : "") + "0.1";
    C += std::string(i ? ", " : "") + (i == 0 ? "1" : "0");
  }
  G += "]";
  H += "]";
  C += "]";
  const auto dir = fresh_dir("motor_order");
  const std::string motor = write_text(dir / "m.yaml", "G: " + G + "\nH: " + H + "\nC: " + C + "\nTs_s: 0.01\n");
  write_text(dir / "s.yaml", "duration_s: 0.01\nmotor: {model: m.yaml}\n");
  auto r = run_in(dir, "run s.yaml --quiet");
  EXPECT_EQ(r.exit_code, 2);
  const std::string what = "a model of order " + std::to_string(n) + " (G is " + std::to_string(n) + " x " +
                           std::to_string(n) + "); at most " + std::to_string(kMaxMotorOrder) +
                           " states (a DC motor has 1 or 2)";
  EXPECT_EQ(r.output, motor + ":1: G: " + what + "\n");
  write_text(dir / "s.yaml", "duration_s: 0.01\nmotor:\n  G: " + G + "\n  H: " + H + "\n  C: " + C + "\n");
  r = run_in(dir, "run s.yaml --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output.rfind("s.yaml:3: motor.G: " + what + " (model ", 0), 0u) << r.output;
  EXPECT_FALSE(fs::exists(dir / "runs"));
}

}  // namespace
}  // namespace trackbench
