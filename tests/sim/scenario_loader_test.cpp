// Bad scenarios are refused at load with one line naming the file, the line and the key, exit
// code 2, and nothing written.
#include <gtest/gtest.h>

#include <regex>

#include "cli_helpers.h"
#include "core/error.h"
#include "sim/scenario.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

using testing::fresh_dir;
using testing::run_cli;
using testing::write_text;

// A scenario with a bad line; runs the CLI on it and checks the one-line message, the exit code
// and that the output folder was never created.
void expect_refused(const std::string& test_name, const std::string& yaml, const std::string& expected_message,
                    const std::string& extra_args = "") {
  const auto dir = fresh_dir(test_name);
  const std::string path = write_text(dir / "bad.yaml", yaml);
  const auto out = dir / "out";
  const auto r = run_cli("run " + path + " --out " + out.string() + " --quiet " + extra_args);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, expected_message + "\n");
  EXPECT_FALSE(std::filesystem::exists(out)) << "an output folder was created for a refused scenario";
}

TEST(ScenarioLoader, RejectsAnUnknownKeyNamingFileLineAndKey) {
  const auto dir = fresh_dir("unknown_key");
  expect_refused("unknown_key", "duration_s: 5\nphysics:\n  substep: 4\n",
                 (dir / "bad.yaml").string() +
                     ":3: physics.substep: unknown key (known: substeps, solver_iterations, gravity_mps2, "
                     "ground_friction, wheel_friction, caster_friction, body_friction, wheel_collision, mesh_collision, friction_model)");
}

TEST(ScenarioLoader, RejectsAWrongTypeNamingFileLineAndKey) {
  const auto dir = fresh_dir("wrong_type");
  expect_refused("wrong_type", "duration_s: 5\ncontrol:\n  period_s: fast\n",
                 (dir / "bad.yaml").string() +
                     ":3: control.period_s: expected a number (in (0, 1]), got 'fast'");
}

TEST(ScenarioLoader, RejectsAnOutOfRangeValue) {
  const auto dir = fresh_dir("out_of_range");
  expect_refused("out_of_range", "duration_s: 5\nreference:\n  type: circle\n  radius_m: -1\n",
                 (dir / "bad.yaml").string() + ":4: reference.radius_m: expected a number (in (0, 10000]), got -1");
}

TEST(ScenarioLoader, RejectsNan) {
  const auto dir = fresh_dir("nan");
  expect_refused("nan", "duration_s: 5\ninitial_pose: {x: .nan}\n",
                 (dir / "bad.yaml").string() + ":2: initial_pose.x: expected a number (in [-10000, 10000]), got nan");
}

TEST(ScenarioLoader, RejectsAMissingUrdfFile) {
  const auto dir = fresh_dir("missing_file");
  const std::string path = (dir / "bad.yaml").string();
  expect_refused("missing_file", "duration_s: 5\nrobot:\n  urdf: nowhere.urdf\n",
                 path + ":3: robot.urdf: no such file 'nowhere.urdf' (looked for " + (dir / "nowhere.urdf").string() +
                     ", " + trackbench::testing::source_dir() + "/nowhere.urdf)");
}

TEST(ScenarioLoader, RejectsAnUnknownControllerListingTheKnownOnes) {
  const auto dir = fresh_dir("unknown_controller");
  const auto r = [&] {
    const std::string path = write_text(dir / "bad.yaml", "controller:\n  name: telepathy\n");
    return run_cli("run " + path + " --out " + (dir / "out").string());
  }();
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output.rfind((dir / "bad.yaml").string() + ":2: controller.name: unknown name 'telepathy' (known: ", 0), 0u)
      << r.output;
}

TEST(ScenarioLoader, RejectsABadOverrideNamingTheSetArgument) {
  const auto dir = fresh_dir("bad_override");
  expect_refused("bad_override", "duration_s: 5\n", "--set physics.substeps=0: physics.substeps: expected a integer (in [1, 1000]), got 0",
                 "--set physics.substeps=0");
}

TEST(ScenarioLoader, RejectsMalformedYamlWithItsLine) {
  const auto dir = fresh_dir("malformed");
  expect_refused("malformed", "duration_s: 5\ncontroller: {name: open_loop\n",
                 (dir / "bad.yaml").string() + ":3: malformed YAML: end of map flow not found");
}

TEST(ScenarioLoader, RejectsADurationThatIsNotAWholeNumberOfPeriods) {
  const auto dir = fresh_dir("duration");
  expect_refused("duration", "duration_s: 0.015\n",
                 (dir / "bad.yaml").string() + ":1: duration_s: must be a whole number (>= 1) of control.period_s (0.01 s)");
}

TEST(ScenarioLoader, RejectsAMotorMatrixOfTheWrongShape) {
  const auto dir = fresh_dir("motor_shape");
  expect_refused("motor_shape", "motor:\n  H: [1, 2, 3]\n",
                 (dir / "bad.yaml").string() + ":2: motor.H: expected 2 x 1, got 3 x 1 (model " +
                     trackbench::testing::source_dir() + "/models/motor_paper.yaml)");
}

TEST(ScenarioLoader, RejectsAMissingScenarioFile) {
  const auto r = run_cli("run /nonexistent/scenario.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "/nonexistent/scenario.yaml: no such file\n");
}

TEST(ScenarioLoader, FillsEveryDefaultAndAppliesOverrides) {
  const auto dir = fresh_dir("defaults");
  const std::string path = write_text(dir / "ok.yaml", "duration_s: 2\n");
  const Scenario sc = load_scenario(path, {{"physics.substeps", "5"}, {"reference.center", "[1, 2]"}});
  EXPECT_EQ(sc.name, "ok");
  EXPECT_EQ(sc.substeps, 5);
  EXPECT_DOUBLE_EQ(sc.physics.dt_s, 0.002);
  EXPECT_EQ(sc.reference.choice, "circle");
  EXPECT_EQ(sc.reference.params.number_list("center"), (NumberList{1.0, 2.0}));
  EXPECT_EQ(sc.controller.choice, "open_loop");
  EXPECT_EQ(sc.ticks(), 200);
}

TEST(ScenarioLoader, MotorParametersFromYamlRoundTrip) {
  // The paper's G and H from models/motor_paper.yaml, and back through scenario.resolved.yaml.
  const auto dir = fresh_dir("motor_round_trip");
  const Scenario sc = load_scenario(write_text(dir / "a.yaml", "duration_s: 1\n"));
  EXPECT_EQ(sc.motor.G(1, 0), -64.6204);
  EXPECT_EQ(sc.motor.H(1, 0), 64.6204);
  EXPECT_EQ(sc.motor.C(0, 0), 1.0);
  EXPECT_EQ(sc.motor.C(0, 1), 0.0);
  const Scenario again = load_scenario(write_text(dir / "resolved.yaml", sc.resolved_yaml));
  EXPECT_EQ(again.motor.G, sc.motor.G);
  EXPECT_EQ(again.motor.H, sc.motor.H);
  EXPECT_EQ(again.motor.C, sc.motor.C);
  // The same keys and values; only the notes of where a limit came from change, since the
  // resolved file sets every limit itself ("# from the URDF: ..." becomes "# from the scenario").
  const auto without_notes = [](std::string yaml) { return std::regex_replace(yaml, std::regex("  # [^\n]*"), ""); };
  EXPECT_EQ(without_notes(again.resolved_yaml), without_notes(sc.resolved_yaml));
  EXPECT_NE(again.resolved_yaml.find("max_torque_Nm: 2  # from the scenario\n"), std::string::npos);
}

TEST(ScenarioLoader, PaperMotorFileAndBuiltInModelAgree) {
  const MotorModelParams file = load_motor_model(trackbench::testing::source_dir() + "/models/motor_paper.yaml");
  const MotorModelParams built_in = paper_motor_model();
  EXPECT_EQ(file.G, built_in.G);
  EXPECT_EQ(file.H, built_in.H);
  EXPECT_EQ(file.C, built_in.C);
  EXPECT_EQ(file.D, built_in.D);
  EXPECT_EQ(file.Ts_s, built_in.Ts_s);
}

TEST(ScenarioLoader, CommittedKeyReferenceMatchesTheSchema) {
  // docs/scenario-keys.md is generated from the schema; regenerate with `trackbench keys`.
  const std::string committed = testing::read_text(trackbench::testing::source_dir() + "/docs/scenario-keys.md");
  EXPECT_EQ(committed, scenario_keys_markdown())
      << "run: build/apps/trackbench keys > docs/scenario-keys.md";
}

// Found by the mutation test (tests/mutation): a motor file cut short inside its comment header
// has no YAML document at all, and the message had no line ("FILE: G: required key is missing").
TEST(ScenarioLoader, RejectsAMotorFileOfCommentsOnlyNamingLineOne) {
  const auto dir = fresh_dir("motor_comments_only_model");
  const std::string motor = write_text(dir / "motor.yaml", "# G: [[0.5]]\n# H: [1]\n");
  expect_refused("motor_comments_only", "duration_s: 1\nmotor: {model: " + motor + "}\n",
                 motor + ":1: G: required key is missing");
}

// Found by the scenario fuzzers (fuzz/regressions/): a message quotes what the user wrote, and a
// newline or carriage return in it split the "one line" in two. ConfigError escapes them.
TEST(ScenarioLoader, RejectsANameWithANewlineInOneLine) {
  const auto dir = fresh_dir("name_newline");
  expect_refused("name_newline", "name: \"bad\\nname\"\nduration_s: 1\n",
                 (dir / "bad.yaml").string() +
                     ":1: name: 'bad\\nname': use letters, digits, '_', '-' and '.' only (it names the output folder)");
}

TEST(ScenarioLoader, RejectsAnOverrideWithACarriageReturnInOneLine) {
  const auto dir = fresh_dir("set_carriage_return");
  expect_refused("set_carriage_return", "duration_s: 1\n",
                 "--set name=a\\rb: name: 'a\\rb': use letters, digits, '_', '-' and '.' only (it names the output folder)",
                 "--set \"$(printf 'name=a\\rb')\"");
}

// Found by the scenario fuzzers (fuzz/regressions/*/yaml-cpp-loadall-*): yaml-cpp 0.7's LoadAll
// never returns on a ',' at the top level (",", "- 1\n, 2") and allocates until memory runs out
// (23 GB here before the kernel killed it). The loader refuses such a text before LoadAll sees
// it. Each run has a time limit, and so a bounded memory, in case that guard ever goes.
testing::CliResult run_cli_bounded(const std::string& args) {
  const std::string cmd = "timeout 20 " + trackbench::testing::built(TRACKBENCH_EXE) + " " + args + " 2>&1";
  testing::CliResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(ScenarioLoader, RejectsAStrayCommaAtTheTopLevelInsteadOfExhaustingMemory) {
  const auto dir = fresh_dir("stray_comma");
  const std::string path = write_text(dir / "bad.yaml", "- 1\n, 2\n");
  const auto r = run_cli_bounded("run " + path + " --quiet --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, path + ":2: malformed YAML: a ',' outside any [...] or {...}\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(ScenarioLoader, RejectsAnOverrideOfACommaInsteadOfExhaustingMemory) {
  const auto dir = fresh_dir("override_comma");
  const std::string path = write_text(dir / "ok.yaml", "duration_s: 1\n");
  const auto r = run_cli_bounded("run " + path + " --quiet --out " + (dir / "out").string() + " --set controller.k_rho=,");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, "--set controller.k_rho=,: controller.k_rho: malformed YAML value: a ',' outside any [...] or {...}\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

}  // namespace
}  // namespace trackbench
