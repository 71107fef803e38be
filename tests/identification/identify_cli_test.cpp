// `trackbench identify` where the user meets it (issue 10): a log simulated from the paper's G, H
// with seeded output noise at 30 dB SNR, identified through the command line; the model files it
// writes load as scenarios load models/motor_paper.yaml; bad input is one line and exit 2.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "cli_helpers.h"
#include "controllers/excitation.h"
#include "core/noise.h"
#include "identification/identify.h"
#include "sim/metrics.h"
#include "sim/scenario.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::read_text;
using testing::run_cli;
using testing::write_text;

// Both wheels driven by the excitation signal through the paper's motor, measured with white
// noise of std rms(y) / 10^(30/20) (30 dB SNR on each wheel's output), seeded.
std::string noisy_log(const fs::path& dir, ExcitationParams::Signal signal, double seconds, std::uint64_t seed) {
  const MotorModelParams paper = paper_motor_model();
  ExcitationParams p;
  p.signal = signal;
  p.hold_s = 1.0;
  ExcitationSignal s(p, paper.Ts_s);
  MotorModel left(paper), right(paper);
  const auto n = static_cast<std::size_t>(std::llround(seconds / paper.Ts_s));
  std::vector<double> ul, ur, wl, wr;
  for (std::size_t k = 0; k < n; ++k) {
    const WheelSpeeds u = s.at_tick(static_cast<std::int64_t>(k));
    ul.push_back(u.left);
    ur.push_back(u.right);
    wl.push_back(left.state_output());
    wr.push_back(right.state_output());
    left.advance(u.left);
    right.advance(u.right);
  }
  NoiseSource noise(seed);
  const auto add_noise = [&](std::vector<double>& y) {
    double ms = 0.0;
    for (double v : y) ms += v * v;
    const double sigma = std::sqrt(ms / static_cast<double>(y.size())) / std::pow(10.0, 30.0 / 20.0);
    for (double& v : y) v += sigma * noise.normal();
  };
  add_noise(wl);
  add_noise(wr);
  std::ostringstream csv;
  csv << "t,ul,wl,ur,wr\n";
  for (std::size_t k = 0; k < n; ++k)
    csv << number_to_text(static_cast<double>(k) * paper.Ts_s) << "," << number_to_text(ul[k]) << ","
        << number_to_text(wl[k]) << "," << number_to_text(ur[k]) << "," << number_to_text(wr[k]) << "\n";
  return write_text(dir / "log.csv", csv.str());
}

// The number after "key": in a JSON text, from position `from`.
double json_number_after(const std::string& json, const std::string& key, std::size_t from = 0) {
  const std::size_t at = json.find("\"" + key + "\": ", from);
  if (at == std::string::npos) return std::nan("");
  return std::stod(json.substr(at + key.size() + 4));
}

struct Worst {
  double g = 0.0, h = 0.0, pole = 0.0;
};
// Largest relative errors of the identified model against the paper's: entries of G and H, and
// poles (|p - p_paper| / |p_paper|, each pole against the nearer paper pole).
Worst compare_with_paper(const MotorModelParams& m) {
  const MotorModelParams paper = paper_motor_model();
  Worst w;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) w.g = std::max(w.g, std::abs(m.G(i, j) - paper.G(i, j)) / std::abs(paper.G(i, j)));
    w.h = std::max(w.h, std::abs(m.H(i) - paper.H(i)) / std::abs(paper.H(i)));
  }
  const Eigen::VectorXcd p = m.G.eigenvalues(), q = paper.G.eigenvalues();
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    const double e = std::min(std::abs(p(i) - q(0)), std::abs(p(i) - q(1))) / std::abs(q(0));
    w.pole = std::max(w.pole, e);
  }
  return w;
}

void expect_paper_model_recovered(const std::string& test, ExcitationParams::Signal signal,
                                  const std::string& flags = "") {
  const auto dir = fresh_dir(test);
  const std::string log = noisy_log(dir, signal, 20.0, 7);
  const auto out = dir / "id";
  const auto r = run_cli("identify " + log + " --no-plot --out " + out.string() + " " + flags);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::cout << r.output;
  const std::string json = read_text(out / "identification.json");
  for (const std::string wheel : {"wl", "wr"}) {
    const MotorModelParams m = load_motor_model((out / ("motor_" + wheel + ".yaml")).string());
    const Worst w = compare_with_paper(m);
    std::printf("%s: max relative error G %.4f %%, H %.4f %%, poles %.4f %%\n", wheel.c_str(), 100 * w.g, 100 * w.h,
                100 * w.pole);
    EXPECT_LT(w.g, 0.01) << wheel << "\n" << m.G;
    EXPECT_LT(w.h, 0.01) << wheel << "\n" << m.H;
    EXPECT_LT(w.pole, 0.005) << wheel;
    EXPECT_EQ(m.C(0, 0), 1.0);
    EXPECT_EQ(m.C(0, 1), 0.0);
    // The wheel's own model, on the validation half.
    const std::size_t at = json.find("\"name\": \"" + wheel + "\"");
    ASSERT_NE(at, std::string::npos);
    const double fit = json_number_after(json, "validation_pct", at);
    EXPECT_GT(fit, 95.0) << wheel;
    EXPECT_EQ(json_number_after(json, "delay_ticks", at), 0.0);
  }
  // The shared model (both wheels' data) is the file a scenario names.
  const Worst both = compare_with_paper(load_motor_model((out / "motor.yaml").string()));
  EXPECT_LT(both.g, 0.01);
  EXPECT_LT(both.h, 0.01);
  EXPECT_LT(both.pole, 0.005);
}

TEST(Identify, PrbsFor20sAt30dBGivesThePaperModelBackWithin1PercentAndItsPolesWithinHalfAPercent) {
  expect_paper_model_recovered("identify_prbs", ExcitationParams::Signal::kPrbs);
}

TEST(Identify, StepsFor20sAt30dBGiveThePaperModelBackWithin1PercentAndItsPolesWithinHalfAPercent) {
  expect_paper_model_recovered("identify_step", ExcitationParams::Signal::kStep);
}

// The paper's structure (no zero, 3 parameters): over 40 noise seeds the worst H error from steps
// drops from 1.47 % (free, 11 seeds above 1 %) to 0.22 % (docs/identification.md).
TEST(Identify, TheSecondOrderStructureMeetsTheBoundsFromPrbsAndFromSteps) {
  expect_paper_model_recovered("identify_prbs_so", ExcitationParams::Signal::kPrbs, "--structure second_order");
  expect_paper_model_recovered("identify_step_so", ExcitationParams::Signal::kStep, "--structure second_order");
}

TEST(Identify, DrawsTheValidationPlotWithMatplotlib) {
  if (std::system("/usr/bin/python3 -c 'import matplotlib, numpy' 2>/dev/null") != 0)
    GTEST_SKIP() << "matplotlib is not installed for /usr/bin/python3";
  const auto dir = fresh_dir("identify_plot");
  const std::string log = noisy_log(dir, ExcitationParams::Signal::kPrbs, 20.0, 3);
  const auto r = run_cli("identify " + log + " --quiet --out " + (dir / "id").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "");  // no complaint from the plot script
  EXPECT_GT(fs::file_size(dir / "id" / "identification.png"), 10000u);
  EXPECT_TRUE(fs::exists(dir / "id" / "identification.svg"));
}

TEST(Identify, TheIdentifiedModelFileRunsAsAScenarioMotorModel) {
  const auto dir = fresh_dir("identify_runs");
  const std::string log = noisy_log(dir, ExcitationParams::Signal::kPrbs, 20.0, 3);
  ASSERT_EQ(run_cli("identify " + log + " --no-plot --quiet --out " + (dir / "id").string()).exit_code, 0);
  const std::string scenario = write_text(dir / "s.yaml", "duration_s: 1\nplant: {model: kinematic}\nmotor: {model: " +
                                                              (dir / "id" / "motor.yaml").string() + "}\n");
  const auto r = run_cli("run " + scenario + " --quiet --out " + (dir / "run").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "run" / "trajectory.csv"));
}

TEST(Identify, AnExcitationRunsTrajectoryCsvIsIdentifiedFromItsInputAndWheelSpeedColumns) {
  // The kinematic plant with inner_loop none: ul = wl_cmd is the motor input and wl the motor's
  // output (state 1), exactly, so the fit is the paper's model to round-off.
  const auto dir = fresh_dir("identify_excitation_run");
  const std::string scenario =
      write_text(dir / "s.yaml",
                 "duration_s: 10\nplant: {model: kinematic}\n"
                 "controller: {name: excitation, signal: prbs, amplitude: [4, 3], offset: [1, 1], seed: 5}\n");
  ASSERT_EQ(run_cli("run " + scenario + " --quiet --out " + (dir / "run").string()).exit_code, 0);
  const auto r = run_cli("identify " + (dir / "run" / "trajectory.csv").string() + " --no-plot --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Worst w = compare_with_paper(load_motor_model((dir / "run" / "identification" / "motor.yaml").string()));
  EXPECT_LT(w.g, 2e-4);
  EXPECT_LT(w.h, 2e-4);
  EXPECT_LT(w.pole, 1e-6);
}

TEST(Identify, OnTheFloorTheWheelFollowsTheMotorModelAloneTo99PercentFit) {
  // scenarios/identification/excitation_bullet.yaml: PRBS 3 +- 2 rad/s with the wheels on the
  // Bullet floor (torque limit 2 N m, contacts, the robot's inertia). The measured joint speed
  // against models/motor_paper.yaml run open loop on the same input: measured 99.99 % fit,
  // 0.0005 rad/s rms (docs/identification.md); the bound leaves room for solver changes.
  const auto dir = fresh_dir("identify_floor");
  ASSERT_EQ(run_cli("run " + trackbench::testing::source_dir() +
                    "/scenarios/identification/excitation_bullet.yaml "
                    "--quiet --out " +
                    (dir / "run").string())
                .exit_code,
            0);
  const auto r = run_cli("identify " + (dir / "run" / "trajectory.csv").string() +
                         " --no-plot --quiet --reference-model models/motor_paper.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string json = read_text(dir / "run" / "identification" / "identification.json");
  const std::size_t ref = json.find("\"reference_model\"");
  ASSERT_NE(ref, std::string::npos) << json;
  for (const std::string wheel : {"wl", "wr"}) {
    const std::size_t at = json.find("\"" + wheel + "\": {", ref);
    ASSERT_NE(at, std::string::npos);
    EXPECT_GT(json_number_after(json, "validation_pct", at), 99.0) << wheel;
    EXPECT_LT(json_number_after(json, "rms_error_radps", at), 0.01) << wheel;
  }
  // And what identification finds on the floor is the motor model (poles within 0.5 %).
  EXPECT_LT(compare_with_paper(load_motor_model((dir / "run" / "identification" / "motor.yaml").string())).pole, 0.005);
}

// ---- bad input: one line "FILE...: message", exit 2, nothing written ----

struct Refusal {
  testing::CliResult result;
  bool wrote_anything = false;
};
Refusal identify_text(const std::string& test, const std::string& csv, const std::string& flags = "") {
  const auto dir = fresh_dir(test);
  const std::string log = write_text(dir / "log.csv", csv);
  const auto r = run_cli("identify " + log + " --no-plot --out " + (dir / "out").string() + " " + flags);
  return {r, fs::exists(dir / "out")};
}
std::string prbs_csv(std::size_t rows) {
  std::ostringstream s;
  s << "t,ul,wl,ur,wr\n";
  MotorModel m(paper_motor_model());
  ExcitationSignal x(ExcitationParams{}, 0.01);
  for (std::size_t k = 0; k < rows; ++k) {
    const double u = x.at_tick(static_cast<std::int64_t>(k)).left;
    s << number_to_text(0.01 * static_cast<double>(k)) << "," << u << "," << m.state_output() << "," << u << ","
      << m.state_output() << "\n";
    m.advance(u);
  }
  return s.str();
}
void expect_one_line_refusal(const Refusal& r, const std::string& starts, const std::string& contains) {
  EXPECT_EQ(r.result.exit_code, 2) << r.result.output;
  EXPECT_EQ(r.result.output.find('\n'), r.result.output.size() - 1) << "one line: " << r.result.output;
  EXPECT_NE(r.result.output.find(starts), std::string::npos) << r.result.output;
  EXPECT_NE(r.result.output.find(contains), std::string::npos) << r.result.output;
  EXPECT_FALSE(r.wrote_anything);
}

TEST(IdentifyBadInput, ALogWithoutTheNamedColumnsIsRefusedNamingTheColumn) {
  const auto r = identify_text("bad_columns", "t,left_u,left_w\n0,1,0\n0.01,1,0.3\n");
  expect_one_line_refusal(r, "log.csv: column 'ul': not in the header", "columns: t, left_u, left_w");
}

TEST(IdentifyBadInput, AColumnGivenTwiceInTheHeaderIsRefusedNamingBoth) {
  // Issue 19: two `wl` columns silently used the last one.
  const auto r = identify_text("twice", "t,ul,wl,ur,wr,wl\n0,1,0,1,0,5\n0.01,1,0.3,1,0.3,5\n");
  expect_one_line_refusal(r, "log.csv:1: column 'wl': given twice in the header", "(columns 3 and 6)");
}

TEST(IdentifyBadInput, ALogWithoutAHeaderIsRefused) {
  expect_one_line_refusal(identify_text("no_header", ""), "log.csv: no header line", "column names");
}

TEST(IdentifyBadInput, ATooShortLogIsRefusedWithTheSamplesItNeeds) {
  // Order 2 given: 4 parameters need 80 samples in each part.
  expect_one_line_refusal(identify_text("too_short", prbs_csv(100), "--order 2"),
                          "log.csv: column 'wl': too short: 100 samples", "order 2 needs at least 80 in each part");
  // The order searched: even order 1 (2 parameters, 40 samples in each part) does not fit in 60.
  expect_one_line_refusal(identify_text("too_short_search", prbs_csv(60)),
                          "log.csv: column 'wl': too short: 60 samples", "order 1 needs at least 40 in each part");
}

TEST(IdentifyBadInput, AConstantInputIsRefusedAsNotExciting) {
  std::ostringstream s;
  s << "t,ul,wl,ur,wr\n";
  for (int k = 0; k < 2000; ++k) s << 0.01 * k << ",2,1.9,2,1.9\n";
  expect_one_line_refusal(identify_text("constant", s.str()), "log.csv: column 'ul': the input is constant (2)",
                          "not exciting");
}

TEST(IdentifyBadInput, ANanIsRefusedWithItsLineAndColumn) {
  std::string csv = prbs_csv(2000);
  // Line 11 of the file is data row 10; break its wl.
  std::size_t at = 0;
  for (int line = 1; line < 11; ++line) at = csv.find('\n', at) + 1;
  const std::size_t end = csv.find('\n', at);
  std::string row = csv.substr(at, end - at);
  const std::size_t c1 = row.find(','), c2 = row.find(',', c1 + 1), c3 = row.find(',', c2 + 1);
  row = row.substr(0, c2 + 1) + "nan" + row.substr(c3);
  csv = csv.substr(0, at) + row + csv.substr(end);
  expect_one_line_refusal(identify_text("nan", csv), "log.csv:11: wl: not a finite number ('nan')", "nan");
}

TEST(IdentifyBadInput, AnOrderOutsideOneToThreeIsRefused) {
  for (const std::string order : {"0", "4"}) {
    const auto r = identify_text("order_" + order, prbs_csv(2000), "--order " + order);
    expect_one_line_refusal(r, "--order " + order + ": expected 1, 2 or 3", "");
  }
}

TEST(IdentifyBadInput, AnUnknownStructureOrASecondOrderStructureOfAnotherOrderIsRefused) {
  expect_one_line_refusal(identify_text("bad_structure", prbs_csv(2000), "--structure arx"),
                          "--structure arx: expected free or second_order", "");
  expect_one_line_refusal(identify_text("structure_order", prbs_csv(2000), "--structure second_order --order 3"),
                          "--structure second_order: has order 2, got --order 3", "");
}

TEST(IdentifyBadInput, AMalformedColumnPairOrDelayIsRefused) {
  expect_one_line_refusal(identify_text("bad_pair", prbs_csv(2000), "--columns ul"),
                          "--columns ul: expected INPUT:OUTPUT", "");
  expect_one_line_refusal(identify_text("bad_delay", prbs_csv(2000), "--delay soon"), "--delay soon: expected", "auto");
}

TEST(IdentifyBadInput, AnUnevenlySampledLogIsRefused) {
  std::string csv = prbs_csv(2000);
  const std::size_t at = csv.find("\n0.05,");
  ASSERT_NE(at, std::string::npos);
  csv.replace(at, 6, "\n0.055,");
  expect_one_line_refusal(identify_text("uneven", csv), "log.csv: column 't': not evenly sampled", "--period");
}

}  // namespace
}  // namespace trackbench
