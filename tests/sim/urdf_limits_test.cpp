// The wheel joints' <limit effort velocity> in the URDF bound the motor torque and the wheel
// speed unless the scenario sets them (issue 11, item 3), and scenario.resolved.yaml says where
// each limit came from. Through the command line, on the open-loop straight run (5 rad/s).
#include <gtest/gtest.h>

#include <cmath>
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

using trackbench::testing::kSource;


// models/diffbot.urdf with its wheel joints' <limit> element replaced by `limit` (empty: none).
std::string diffbot_with_limit(const fs::path& dir, const std::string& limit) {
  std::string urdf = read_text(kSource + "/models/diffbot.urdf");
  const std::string stock = "<limit effort=\"2\" velocity=\"30\"/>";
  for (size_t at = urdf.find(stock); at != std::string::npos; at = urdf.find(stock, at + limit.size()))
    urdf.replace(at, stock.size(), limit);
  return write_text(dir / "robot.urdf", urdf);
}

struct StraightRun {
  int exit_code;
  std::string output, metrics, resolved, trajectory;
};
StraightRun straight(const fs::path& dir, const std::string& sets) {
  const auto r = run_cli("run " + kSource + "/scenarios/open_loop_straight.yaml --quiet --set duration_s=3 " + sets +
                         " --out " + (dir / "out").string());
  return {r.exit_code, r.output, read_text(dir / "out" / "metrics.json"), read_text(dir / "out" / "scenario.resolved.yaml"),
          read_text(dir / "out" / "trajectory.csv")};
}

TEST(UrdfLimits, TheStockRobotsLimitsComeFromItsUrdf) {
  const auto dir = fresh_dir("urdf_limits_stock");
  const StraightRun r = straight(dir, "");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.resolved.find("  max_torque_Nm: 2  # from the URDF: <limit effort> of the wheel joints\n"),
            std::string::npos)
      << r.resolved;
  EXPECT_NE(r.resolved.find("  max_wheel_speed_radps: 30  # from the URDF: <limit velocity> of the wheel joints\n"),
            std::string::npos)
      << r.resolved;
}

TEST(UrdfLimits, ALowerEffortLimitInTheUrdfMakesTheRunHitItAndTheScenarioWins) {
  const auto stock_dir = fresh_dir("urdf_limits_stock_run");
  const StraightRun stock = straight(stock_dir, "");
  ASSERT_EQ(stock.exit_code, 0) << stock.output;

  const auto dir = fresh_dir("urdf_limits_effort");
  const std::string urdf = diffbot_with_limit(dir, "<limit effort=\"0.2\" velocity=\"30\"/>");
  const StraightRun weak = straight(dir, "--set robot.urdf=" + urdf);
  ASSERT_EQ(weak.exit_code, 0) << weak.output;
  EXPECT_NE(weak.resolved.find("  max_torque_Nm: 0.2  # from the URDF: <limit effort> of the wheel joints\n"),
            std::string::npos)
      << weak.resolved;
  // 0.2 N m on each 0.06 m wheel pushes the 2.95 kg robot at no more than 2.3 m/s^2: the motors sit
  // at the limit while the stock robot's (2 N m) spin up freely, and the robot falls behind.
  EXPECT_GT(json_number(weak.metrics, "time_at_torque_limit_s"), 0.05) << weak.metrics;
  EXPECT_GT(json_number(weak.metrics, "time_at_torque_limit_s"), 5 * json_number(stock.metrics, "time_at_torque_limit_s"));
  EXPECT_LT(json_number(weak.metrics, "final_x_m"), json_number(stock.metrics, "final_x_m") - 0.005);

  // The scenario's value wins over the URDF's, and then the run is the stock robot's, byte for byte.
  const auto over_dir = fresh_dir("urdf_limits_override");
  const StraightRun over = straight(over_dir, "--set robot.urdf=" + urdf + " --set motor.max_torque_Nm=2");
  ASSERT_EQ(over.exit_code, 0) << over.output;
  EXPECT_NE(over.resolved.find("  max_torque_Nm: 2  # from the scenario\n"), std::string::npos) << over.resolved;
  EXPECT_EQ(over.trajectory, stock.trajectory);
}

TEST(UrdfLimits, TheVelocityLimitClampsTheWheelSpeedsAndNoLimitMeansTheDefaults) {
  const auto dir = fresh_dir("urdf_limits_velocity");
  const std::string urdf = diffbot_with_limit(dir, "<limit effort=\"2\" velocity=\"3\"/>");
  const StraightRun slow = straight(dir, "--set robot.urdf=" + urdf);
  ASSERT_EQ(slow.exit_code, 0) << slow.output;
  EXPECT_NE(slow.resolved.find("  max_wheel_speed_radps: 3  # from the URDF"), std::string::npos) << slow.resolved;
  // Commanded 5 rad/s, clamped to 3 for the whole run: 3 s at 0.18 m/s is about 0.54 m.
  EXPECT_NEAR(json_number(slow.metrics, "time_at_speed_limit_s"), 3.0, 1e-9) << slow.metrics;
  EXPECT_NEAR(json_number(slow.metrics, "final_x_m"), 0.54, 0.02) << slow.metrics;

  const auto none_dir = fresh_dir("urdf_limits_none");
  const std::string bare = diffbot_with_limit(none_dir, "");
  const StraightRun none = straight(none_dir, "--set robot.urdf=" + bare);
  ASSERT_EQ(none.exit_code, 0) << none.output;
  EXPECT_NE(none.resolved.find("  max_torque_Nm: 2  # default: the URDF's wheel joints give no <limit effort>\n"),
            std::string::npos)
      << none.resolved;
  EXPECT_NE(none.resolved.find("  max_wheel_speed_radps: 30  # default: the URDF's wheel joints give no <limit velocity>\n"),
            std::string::npos)
      << none.resolved;
}

}  // namespace
}  // namespace trackbench
