// Bad input that used to get through (issue 13, items 5 and 9), through the command line: each is
// one line naming the file, line and key, exit code 2, and nothing written.
#include <gtest/gtest.h>

#include <filesystem>

#include "cli_helpers.h"

namespace trackbench {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::run_cli;
using testing::write_text;

struct Refusal {
  std::string out_dir;
  testing::CliResult result;
};

Refusal run_file(const std::string& test, const std::string& text) {
  const auto dir = fresh_dir(test);
  const std::string path = write_text(dir / "s.yaml", text);
  return {(dir / "out").string(), run_cli("run " + path + " --quiet --out " + (dir / "out").string())};
}

TEST(BadInput, AScenarioNameThatIsAPathIsRefusedAndNothingIsWrittenOutsideRuns) {
  const auto dir = fresh_dir("bad_name");
  const fs::path evil = dir / "evil_absolute";
  for (const std::string& name : {evil.string(), std::string("../../escaped"), std::string("..")}) {
    const std::string path = write_text(dir / "s.yaml", "name: " + name + "\nduration_s: 0.01\n");
    // No --out: the default is runs/<name>, which the name must not leave.
    const auto r = run_cli("run " + path + " --quiet");
    EXPECT_EQ(r.exit_code, 2) << name;
    EXPECT_EQ(r.output.rfind(path + ":1: name: '" + name + "'", 0), 0u) << r.output;
  }
  EXPECT_FALSE(fs::exists(evil));
  // A file name that is not a safe folder name becomes one.
  const std::string odd = write_text(dir / "my scenario.yaml", "duration_s: 0.01\n");
  const auto r = run_cli("run '" + odd + "' --quiet --out " + (dir / "odd").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(testing::read_text(dir / "odd" / "scenario.resolved.yaml").find("name: \"my_scenario\""), std::string::npos);
}

TEST(BadInput, ADuplicateKeyIsAnErrorNotTheFirstOneWinning) {
  auto r = run_file("dup_top", "duration_s: 0.5\nduration_s: 0.2\n");
  EXPECT_EQ(r.result.exit_code, 2);
  EXPECT_NE(r.result.output.find("s.yaml:2: duration_s: given twice (also at line 1)\n"), std::string::npos) << r.result.output;
  EXPECT_FALSE(fs::exists(r.out_dir));
  r = run_file("dup_nested", "duration_s: 0.5\ncontroller:\n  name: polar\n  k_rho: 0.2\n  k_rho: 0.3\n");
  EXPECT_EQ(r.result.exit_code, 2);
  EXPECT_NE(r.result.output.find("s.yaml:5: controller.k_rho: given twice (also at line 4)\n"), std::string::npos) << r.result.output;
  // In a motor model file too.
  const auto dir = fresh_dir("dup_motor");
  const std::string motor = write_text(dir / "m.yaml", "G: [[0.9, 0], [0, 0.9]]\nH: [0.1, 0]\nC: [1, 0]\nTs_s: 0.01\nTs_s: 0.02\n");
  const std::string path = write_text(dir / "s.yaml", "duration_s: 0.5\nmotor: {model: m.yaml}\n");
  const auto m = run_cli("run " + path + " --quiet --out " + (dir / "out").string());
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_EQ(m.output, motor + ":5: Ts_s: given twice (also at line 4)\n");
}

TEST(BadInput, ASecondYamlDocumentIsAnErrorNotIgnored) {
  const auto r = run_file("two_docs", "duration_s: 0.5\n---\nduration_s: 0.2\n");
  EXPECT_EQ(r.result.exit_code, 2);
  EXPECT_NE(r.result.output.find(
                "s.yaml:3: a second YAML document (after ---) would be ignored: one scenario or model per file\n"),
            std::string::npos)
      << r.result.output;
  EXPECT_FALSE(fs::exists(r.out_dir));
}

TEST(BadInput, AQuotedNumberIsAStringNotANumber) {
  auto r = run_file("quoted_number", "duration_s: '0.5'\n");
  EXPECT_EQ(r.result.exit_code, 2);
  EXPECT_NE(r.result.output.find("s.yaml:1: duration_s: expected a number (in (0, 86400]), got '0.5' (quoted: a string)\n"),
            std::string::npos)
      << r.result.output;
  r = run_file("quoted_bool", "duration_s: 0.5\noutput: {trajectory: \"false\"}\n");
  EXPECT_EQ(r.result.exit_code, 2);
  EXPECT_NE(r.result.output.find("s.yaml:2: output.trajectory: expected a boolean, got 'false' (quoted: a string)"), std::string::npos) << r.result.output;
  // A quoted string is still a string.
  r = run_file("quoted_string", "duration_s: 0.01\ncontroller: {name: 'polar'}\n");
  EXPECT_EQ(r.result.exit_code, 0) << r.result.output;
}

TEST(BadInput, AnUnstableMotorModelIsRefusedUnlessTheScenarioSaysItIsMeant) {
  // G = 2 I: both eigenvalues 2, the speed doubles every tick; before, the run went on and wrote
  // null into metrics.json with exit 0.
  auto r = run_file("unstable_motor", "duration_s: 20\ncontroller: {name: polar}\nmotor:\n  G: [[2, 0], [0, 2]]\n");
  EXPECT_EQ(r.result.exit_code, 2);
  EXPECT_NE(r.result.output.find("s.yaml:4: motor.G: the model is unstable (largest |eigenvalue| 2 >= 1: the wheel "
                                 "speed would grow without bound); set motor.allow_unstable: true to run it anyway"),
            std::string::npos)
      << r.result.output;
  EXPECT_FALSE(fs::exists(r.out_dir));
  // Meant: it runs, and stops with status non_finite and exit 4 when the state overflows.
  r = run_file("unstable_motor_meant",
               "duration_s: 20\ncontroller: {name: polar}\nmotor:\n  G: [[2, 0], [0, 2]]\n  allow_unstable: true\n");
  EXPECT_EQ(r.result.exit_code, 4) << r.result.output;
  EXPECT_NE(r.result.output.find("the robot's state went non-finite at tick "), std::string::npos) << r.result.output;
  EXPECT_NE(testing::read_text(fs::path(r.out_dir) / "metrics.json").find("\"status\": \"non_finite\""), std::string::npos);
}

TEST(BadInput, AUrdfChainOfTenThousandLinksIsRefusedNotAStackOverflow) {
  // Before, the recursive visit of the link tree ran out of stack (SIGSEGV) on such a file.
  const auto dir = fresh_dir("urdf_deep");
  std::string urdf = "<robot name=\"deep\">\n";
  const char* inertial = "<inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>";
  for (int i = 0; i <= 10000; ++i) urdf += "<link name=\"l" + std::to_string(i) + "\">" + inertial + "</link>\n";
  for (int i = 1; i <= 10000; ++i)
    urdf += "<joint name=\"j" + std::to_string(i) + "\" type=\"fixed\"><parent link=\"l" + std::to_string(i - 1) +
            "\"/><child link=\"l" + std::to_string(i) + "\"/></joint>\n";
  const std::string urdf_path = write_text(dir / "deep.urdf", urdf + "</robot>\n");
  const std::string path = write_text(dir / "s.yaml", "duration_s: 1\nrobot: {urdf: deep.urdf}\n");
  const auto r = run_cli("run " + path + " --quiet --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  // Line 67: <robot> is line 1, link l0 line 2.
  EXPECT_EQ(r.output, urdf_path + ":67: link 'l65': the tree of links is deeper than 64 (a wheeled robot needs two or "
                                  "three levels)\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// Found by the mutation test (tests/mutation) when the shipped scenarios grew: a duration shorter
// than the default period named no line, as the file has no control.period_s.
TEST(BadInput, ADurationShorterThanTheDefaultPeriodNamesTheDurationsLine) {
  const auto r = run_file("tiny_duration", "name: t\nduration_s: 5e-324\n");
  EXPECT_EQ(r.result.exit_code, 2) << r.result.output;
  EXPECT_NE(r.result.output.find("s.yaml:2: control.period_s: longer than duration_s"), std::string::npos)
      << r.result.output;
  EXPECT_FALSE(fs::exists(r.out_dir));
}

// And a built-in controller whose design fails during the run (lqr_tracking's Riccati equation
// with a weight of 1e26 has no converging solution) ended the program with exit 1: it is a
// failed controller, exit 4, the outputs up to that tick, the controller and its reason named.
TEST(BadInput, ABuiltInControllerWhoseDesignFailsInTheRunEndsTheRunNotTheProgram) {
  const auto dir = fresh_dir("lqr_huge_q");
  const auto r = run_cli("run " + testing::kScenarios + "paper/circle_lqr.yaml --quiet --out " + (dir / "out").string() +
                         " --set 'controller.q=[0.98, 99999999999999999999999999, 0.98]' --set duration_s=0.3");
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("controller 'lqr_tracking' failed in reset(): solve_dare"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("at tick 0 (t = 0 s)"), std::string::npos) << r.output;
  const std::string metrics = testing::read_text(dir / "out" / "metrics.json");
  EXPECT_NE(metrics.find("\"status\": \"controller_error\""), std::string::npos) << metrics;
  for (const auto& e : fs::directory_iterator(dir / "out")) EXPECT_NE(e.path().extension(), ".tmp") << e.path();
}

}  // namespace
}  // namespace trackbench
