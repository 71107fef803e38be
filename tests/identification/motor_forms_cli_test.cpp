// Motor models in other forms and at other sample times, through the command line (issue 10).
#include <gtest/gtest.h>

#include <filesystem>

#include "cli_helpers.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::read_text;
using testing::run_cli;
using testing::write_text;

using trackbench::testing::kSource;

TEST(MotorFormsCli, ThePaperModelRunsAt5msByConversion) {
  // The paper's 10 ms model is converted (logm, then the zero-order hold at 5 ms) instead of
  // being refused; scenario.resolved.yaml keeps the converted model at Ts_s 0.005.
  const auto dir = fresh_dir("forms_5ms");
  const std::string s = write_text(dir / "s.yaml",
                                   "duration_s: 1\nplant: {model: kinematic}\n"
                                   "controller: {name: polar}\ninner_loop: {name: lqr_servo}\n");
  const auto r = run_cli("run " + s + " --quiet --set control.period_s=0.005 --out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string resolved = read_text(dir / "out" / "scenario.resolved.yaml");
  EXPECT_NE(resolved.find("Ts_s: 0.005"), std::string::npos) << resolved;
  // The resolved file repeats the run exactly.
  const auto again = run_cli("run " + (dir / "out" / "scenario.resolved.yaml").string() + " --quiet --out " +
                             (dir / "again").string());
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(read_text(dir / "out" / "trajectory.csv"), read_text(dir / "again" / "trajectory.csv"));
}

TEST(MotorFormsCli, AModelWithANegativeRealEigenvalueIsRefusedAtAnotherPeriodWithTheReason) {
  const auto dir = fresh_dir("forms_refused");
  const std::string model = write_text(dir / "m.yaml", "G: [[-0.5]]\nH: [1.5]\nC: [1]\nTs_s: 0.01\n");
  const std::string s = write_text(dir / "s.yaml", "duration_s: 1\nmotor: {model: " + model +
                                                       "}\n"
                                                       "control: {period_s: 0.005}\n");
  const auto r = run_cli("run " + s + " --quiet --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output.rfind(s + ":3: control.period_s: the motor model (Ts_s = 0.01 s", 0), 0u) << r.output;
  EXPECT_NE(r.output.find("negative real axis"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(MotorFormsCli, SecondOrderAndDcMotorFilesRunAndDesignTheLqrServo) {
  const auto dir = fresh_dir("forms_files");
  for (const std::string model : {"models/motor_paper_second_order.yaml", "models/motor_dc_example.yaml"}) {
    const std::string s =
        write_text(dir / "s.yaml", "duration_s: 2\nplant: {model: kinematic}\nmotor: {model: " + kSource + "/" + model +
                                       "}\ncontroller: {name: polar}\n"
                                       "inner_loop: {name: lqr_servo}\n");
    const auto r = run_cli("run " + s + " --quiet --out " + (dir / "out").string());
    EXPECT_EQ(r.exit_code, 0) << model << ": " << r.output;
    const auto lqr = run_cli("lqr --model " + kSource + "/" + model + " --period 0.005");
    EXPECT_EQ(lqr.exit_code, 0) << lqr.output;
    EXPECT_NE(lqr.output.find("Ts = 0.005 s"), std::string::npos) << lqr.output;
  }
  // The second-order form at 10 ms is the paper's motor: the servo gain is the paper's K to the
  // same 3e-4 as the discrete file gives (paper-notes).
  const auto lqr = run_cli("lqr --model " + kSource + "/models/motor_paper_second_order.yaml");
  EXPECT_NE(lqr.output.find("K_x (on the motor state) = [-0.782"), std::string::npos) << lqr.output;
}

TEST(MotorFormsCli, AnUnknownFormIsRefusedNamingTheForms) {
  const auto dir = fresh_dir("forms_unknown");
  const std::string model = write_text(dir / "m.yaml", "form: laplace\nwn_radps: 80\n");
  const auto r = run_cli("lqr --model " + model);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output,
            model + ":1: form: expected one of: discrete, continuous, second_order, dc_motor, got 'laplace'\n");
}

}  // namespace
}  // namespace trackbench
