// Nav2's three controllers (regulated_pure_pursuit, graceful, mppi) run through the CLI on the physics,
// as a user runs them: scenarios/figure_eight.yaml and scenarios/line.yaml with the controller swapped
// in (the lqr_servo inner loop kept). The bounds are derived in the controllers' unit tests
// (tests/controllers/*_test.cpp) and restated here; the tracking window starts at a quarter of the run.
// mppi's run is fixed by the scenario's seed: the same seed gives trajectory.csv byte for byte.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tests/sim/cli_helpers.h"

namespace trackbench {
namespace {

using testing::csv_columns;
using testing::fresh_dir;
using testing::json_number;
using testing::read_text;
using testing::run_cli;
using testing::source_dir;

struct Nav2Run {
  int exit_code = -1;
  std::string output;
  std::string metrics;
  std::string trajectory;
};

Nav2Run nav2_run(const std::string& scenario, const std::string& controller, const std::string& dir_name,
                 const std::string& extra = "") {
  const auto dir = fresh_dir(dir_name);
  // --entry pure_pursuit: the compare entry whose controller block is the name alone.
  const auto r = run_cli("run " + source_dir() + "/scenarios/" + scenario + " --entry pure_pursuit --quiet --out " +
                         dir.string() + " --set controller.name=" + controller + " " + extra);
  Nav2Run out{r.exit_code, r.output, read_text(dir / "metrics.json"), read_text(dir / "trajectory.csv")};
  return out;
}

double nav2_final_error(const std::string& trajectory) {
  const auto c = csv_columns(trajectory);
  return c.at("e_norm").back();
}

TEST(Nav2ControllersCli, FigureEightWithinEachControllersBound) {
  // regulated_pure_pursuit: the 0.3 m chord's sagitta at the lobes' tightest bend, 45 mm, + 5 mm lag.
  // graceful: no feed-forward, the target 3 s ahead cuts the lobes: within the 0.1 m start offset.
  // mppi: the feed-forward controllers' 2 cm (tests/controllers/tracking_test.cpp).
  const struct {
    const char* controller;
    double bound_m;
  } cases[] = {{"regulated_pure_pursuit", 0.05}, {"graceful", 0.1}, {"mppi", 0.02}};
  for (const auto& c : cases) {
    const Nav2Run r = nav2_run("figure_eight.yaml", c.controller, std::string("nav2_eight_") + c.controller);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.metrics.find("\"status\": \"completed\""), std::string::npos) << c.controller;
    EXPECT_LT(json_number(r.metrics, "max_error_norm_m"), c.bound_m) << c.controller;
  }
}

TEST(Nav2ControllersCli, LineConvergesForEachController) {
  // 0.2 m off a line at 0.2 m/s for 20 s: each ends within 5 mm (the motors' lag bound of the kinematic
  // tests); the approach never takes the robot much further than its 0.2 m start (1.5 cm: the physics'
  // start-up).
  for (const char* controller : {"regulated_pure_pursuit", "graceful", "mppi"}) {
    const Nav2Run r = nav2_run("line.yaml", controller, std::string("nav2_line_") + controller);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_LT(nav2_final_error(r.trajectory), 0.005) << controller;
    EXPECT_LT(json_number(r.metrics, "run_max_error_norm_m"), 0.215) << controller;
  }
}

TEST(Nav2ControllersCli, MppiIsFixedByTheSeed) {
  const std::string shorter = "--set duration_s=3";
  const Nav2Run a = nav2_run("line.yaml", "mppi", "nav2_mppi_seed_a", shorter);
  const Nav2Run b = nav2_run("line.yaml", "mppi", "nav2_mppi_seed_b", shorter);
  const Nav2Run c = nav2_run("line.yaml", "mppi", "nav2_mppi_seed_c", shorter + " --set seed=2");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(c.exit_code, 0) << c.output;
  ASSERT_FALSE(a.trajectory.empty());
  EXPECT_TRUE(a.trajectory == b.trajectory) << "the same scenario and seed gave two trajectory.csv";
  EXPECT_FALSE(a.trajectory == c.trajectory) << "another seed gave the same trajectory.csv";
}

TEST(Nav2ControllersCli, BadParametersGetOneLineErrors) {
  const struct {
    const char* controller;
    const char* set;
    const char* message;
  } cases[] = {
      {"regulated_pure_pursuit", "controller.max_lookahead_dist=0.1",
       "controller.max_lookahead_dist: must be at least min_lookahead_dist (0.1 < 0.3)"},
      {"regulated_pure_pursuit", "controller.lookahead_time=0", "controller.lookahead_time: expected a number (> 0), got 0"},
      {"graceful", "controller.v_linear_min=0.6", "controller.v_linear_min: must not exceed v_linear_max (0.6 > 0.5)"},
      {"graceful", "controller.lambda=0.5", "controller.lambda: expected a number (>= 1), got 0.5"},
      {"mppi", "controller.vx_min=0.6", "controller.vx_min: must not exceed vx_max (0.6 > 0.5)"},
      {"mppi", "controller.batch_size=0", "controller.batch_size: expected a integer (in [1, 1e+05]), got 0"},
      {"mppi", "controller.temperature=0", "controller.temperature: expected a number (> 0), got 0"},
  };
  for (const auto& c : cases) {
    const Nav2Run r = nav2_run("line.yaml", c.controller, "nav2_bad", std::string("--set ") + c.set);
    EXPECT_EQ(r.exit_code, 2) << c.set;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.set << ": " << r.output;
    EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << "one line: " << r.output;
  }
}

}  // namespace
}  // namespace trackbench
