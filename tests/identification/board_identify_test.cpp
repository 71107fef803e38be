// End to end over loopback (issue 10): scripts/identify_board --emulator runs the excitation
// scenario through HIL plant_on_board against trackbench-board-emu, identifies the log, and runs
// Table I with the paper's model and with the identified one. The emulator's motor is the paper's
// model (hil/board_emulator.h), so that is what must come back.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_helpers.h"
#include "sim/scenario.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

namespace fs = std::filesystem;

testing::CliResult run_script(const std::string& args) {
  return testing::run_shell("BUILD_DIR=" + trackbench::testing::binary_dir() + " " + trackbench::testing::source_dir() +
                            "/scripts/identify_board " + args);
}

// The largest distance between the two runs' positions at the same tick (columns x, y).
double largest_distance(const fs::path& a, const fs::path& b) {
  std::ifstream fa(a), fb(b);
  std::string la, lb;
  std::getline(fa, la);
  std::getline(fb, lb);
  double worst = 0.0;
  std::size_t rows = 0;
  while (std::getline(fa, la) && std::getline(fb, lb)) {
    const auto xy = [](const std::string& line) {
      std::stringstream ss(line);
      std::string t, x, y;
      std::getline(ss, t, ',');
      std::getline(ss, x, ',');
      std::getline(ss, y, ',');
      return std::pair<double, double>{std::stod(x), std::stod(y)};
    };
    const auto [xa, ya] = xy(la);
    const auto [xb, yb] = xy(lb);
    worst = std::max(worst, std::hypot(xa - xb, ya - yb));
    ++rows;
  }
  EXPECT_EQ(rows, 20000u);  // 200 s at 10 ms, both files complete
  return worst;
}

TEST(IdentifyBoard, ExcitationOnTheEmulatorGivesBackItsModelAndTableIWithItTracksWithin1mm) {
  const fs::path out = testing::fresh_dir("identify_board");
  const auto r = run_script("--emulator --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::cout << r.output;
  const MotorModelParams paper = paper_motor_model();
  const MotorModelParams m = load_motor_model((out / "identification" / "motor.yaml").string());
  double worst_g = 0.0, worst_h = 0.0, worst_pole = 0.0;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) worst_g = std::max(worst_g, std::abs(m.G(i, j) / paper.G(i, j) - 1.0));
    worst_h = std::max(worst_h, std::abs(m.H(i) / paper.H(i) - 1.0));
  }
  const Eigen::VectorXcd p = m.G.eigenvalues(), q = paper.G.eigenvalues();
  for (int i = 0; i < 2; ++i)
    worst_pole = std::max(worst_pole, std::min(std::abs(p(i) - q(0)), std::abs(p(i) - q(1))) / std::abs(q(0)));
  std::printf("board: max relative error G %.2e, H %.2e, poles %.2e\n", worst_g, worst_h, worst_pole);
  EXPECT_LT(worst_g, 0.01);
  EXPECT_LT(worst_h, 0.01);
  EXPECT_LT(worst_pole, 0.005);
  const std::string json = testing::read_text(out / "identification" / "identification.json");
  // The link adds one tick (the board answers a command with the speed before it): found, reported.
  EXPECT_NE(json.find("\"delay_ticks\": 1"), std::string::npos) << json;
  std::size_t at = 0;
  int fits = 0;
  while ((at = json.find("\"validation_pct\": ", at)) != std::string::npos) {
    at += 18;
    EXPECT_GT(std::stod(json.substr(at)), 95.0);
    ++fits;
  }
  EXPECT_EQ(fits, 4);  // wl, wr, and the shared model on each
  for (const std::string run : {"polar", "lqr"}) {
    const double d = largest_distance(out / "table1_paper" / run / "trajectory.csv",
                                      out / "table1_identified" / run / "trajectory.csv");
    std::printf("Table I %s: largest distance between the runs %.3g m\n", run.c_str(), d);
    EXPECT_LT(d, 1e-3) << run;
  }
}

}  // namespace
}  // namespace trackbench
