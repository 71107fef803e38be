// Identification that doubts itself (issue 18, section 4), through the command line, on logs this
// file generates from motors trackbench's own model does not contain: a first-order motor behind a
// 2-tick delay, an overdamped second-order motor, a model with a pole at exactly z = 0, and noise
// at a given SNR from a fixed seed. Each test failed on the code before (docs/identification.md,
// section "Choosing the order and the delay").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "cli_helpers.h"
#include "controllers/excitation.h"
#include "core/motor_model.h"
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

constexpr double kTs = 0.01;  // [s]
constexpr std::size_t kRows = 2000;

// y(k) = -a1 y(k-1) - ... + b1 u(k-1-d) + ... from rest: the discrete transfer function B / A.
std::vector<double> simulate_tf(const std::vector<double>& a, const std::vector<double>& b, int delay,
                                const std::vector<double>& u) {
  std::vector<double> y(u.size(), 0.0);
  for (std::size_t k = 0; k < u.size(); ++k) {
    double v = 0.0;
    for (std::size_t i = 1; i <= a.size(); ++i)
      if (k >= i) v -= a[i - 1] * y[k - i];
    for (std::size_t i = 1; i <= b.size(); ++i)
      if (k >= i + static_cast<std::size_t>(delay)) v += b[i - 1] * u[k - i - static_cast<std::size_t>(delay)];
    y[k] = v;
  }
  return y;
}

// PRBS +-5 rad/s switching every tick, the wheels uncorrelated (docs/identification.md).
std::vector<double> prbs_input(int wheel) {
  ExcitationSignal s(ExcitationParams{}, kTs);
  std::vector<double> u;
  for (std::size_t k = 0; k < kRows; ++k) {
    const WheelSpeeds w = s.at_tick(static_cast<std::int64_t>(k));
    u.push_back(wheel == 0 ? w.left : w.right);
  }
  return u;
}

// White noise of std rms(y) / 10^(snr/20), seeded.
void add_noise(std::vector<double>& y, double snr_db, std::uint64_t seed) {
  NoiseSource noise(seed);
  double ms = 0.0;
  for (double v : y) ms += v * v;
  const double sigma = std::sqrt(ms / static_cast<double>(y.size())) / std::pow(10.0, snr_db / 20.0);
  for (double& v : y) v += sigma * noise.normal();
}

// Both wheels through the same motor (a function of the input), optionally noisy.
template <class Motor>
std::string write_log(const fs::path& dir, Motor motor, double snr_db = 0.0) {
  const std::vector<double> ul = prbs_input(0), ur = prbs_input(1);
  std::vector<double> wl = motor(ul), wr = motor(ur);
  if (snr_db > 0.0) {
    add_noise(wl, snr_db, 11);
    add_noise(wr, snr_db, 12);
  }
  std::ostringstream csv;
  csv << "t,ul,wl,ur,wr\n";
  for (std::size_t k = 0; k < kRows; ++k)
    csv << number_to_text(static_cast<double>(k) * kTs) << "," << number_to_text(ul[k]) << "," << number_to_text(wl[k])
        << "," << number_to_text(ur[k]) << "," << number_to_text(wr[k]) << "\n";
  return write_text(dir / "log.csv", csv.str());
}

// The first-order motor 1 / (tau s + 1), tau = 50 ms, held at 10 ms: y(k) = p y(k-1) + (1 - p) u(k-1).
const double kPole = std::exp(-kTs / 0.05);
std::vector<double> first_order(const std::vector<double>& u, int delay) {
  return simulate_tf({-kPole}, {1.0 - kPole}, delay, u);
}
MotorModelParams first_order_model() {
  MotorModelParams m;
  m.G = Eigen::MatrixXd::Constant(1, 1, kPole);
  m.H = Eigen::MatrixXd::Constant(1, 1, 1.0 - kPole);
  m.C = Eigen::MatrixXd::Constant(1, 1, 1.0);
  m.D = Eigen::MatrixXd::Zero(1, 1);
  m.Ts_s = kTs;
  return m;
}

// The overdamped motor wn = 42.9 rad/s, zeta = 1.17 (poles -24.17 and -76.21 1/s), no zero, held.
MotorModelParams overdamped_model() { return discretise_zoh(continuous_model(SecondOrderMotor{42.9, 1.17, 1.0}), kTs); }
std::vector<double> run_model(const MotorModelParams& p, const std::vector<double>& u) {
  MotorModel m(p);
  std::vector<double> y;
  for (double v : u) {
    y.push_back(m.state_output());
    m.advance(v);
  }
  return y;
}

double max_step_difference(const MotorModelParams& a, const MotorModelParams& b) {
  const std::size_t samples = static_cast<std::size_t>(1.5 / kTs) + 1;
  const std::vector<double> ya = ident::step_response(a, samples), yb = ident::step_response(b, samples);
  double worst = 0.0;
  for (std::size_t k = 0; k < samples; ++k) worst = std::max(worst, std::abs(ya[k] - yb[k]));
  return worst;
}

// The number after "key": at or after `from`.
double number_after(const std::string& json, const std::string& key, std::size_t from = 0) {
  const std::size_t at = json.find("\"" + key + "\": ", from);
  if (at == std::string::npos) return std::nan("");
  return std::stod(json.substr(at + key.size() + 4));
}
std::size_t model_at(const std::string& json, const std::string& name) {
  return json.find("\"name\": \"" + name + "\"");
}

// A strict JSON reader: python's json with NaN and Infinity refused (parse_constant raising).
bool parses_strictly(const fs::path& file) {
  const std::string script =
      "import json, sys\n"
      "def refuse(c):\n"
      "    raise ValueError(c)\n"
      "json.loads(open(sys.argv[1]).read(), parse_constant=refuse)\n";
  const std::string py = write_text(file.parent_path() / "strict_json.py", script);
  return testing::run_shell("/usr/bin/python3 " + py + " " + file.string()).exit_code == 0;
}

// TRACKBENCH_IDENTIFY_EXE runs these tests against another build (that is how they were seen to
// fail on the code before: TRACKBENCH_IDENTIFY_EXE=/path/to/main/build/apps/trackbench).
std::string executable() {
  const char* other = std::getenv("TRACKBENCH_IDENTIFY_EXE");
  return other && *other ? other : trackbench::testing::built(TRACKBENCH_EXE);
}
testing::CliResult identify(const std::string& log, const fs::path& out, const std::string& flags = "") {
  // A bound on the time: the code before this change did not return on some of these logs. 300 s:
  // the longest log here takes about 8 s in Release and over a minute under the sanitizers.
  return testing::run_shell("timeout 300 " + executable() + " identify " + log + " --no-plot --out " + out.string() +
                            " " + flags);
}

TEST(IdentifyDoubts, APoleAtExactlyZeroIsNullInTheJsonWithTheReasonAndTheFileParsesStrictly) {
  // y = (z + 0.5) / (z (z - 0.5)) u: order 2 with one pole at exactly z = 0, noise free. log(0) is
  // -inf: the code before wrote "poles_s": [[-inf, 0], ...], which no JSON reader accepts.
  const auto dir = fresh_dir("doubts_pole_at_zero");
  const std::string log = write_log(dir, [](const std::vector<double>& u) {
    return simulate_tf({-0.5, 0.0}, {1.0, 0.5}, 0, u);
  });
  const auto r = identify(log, dir / "id", "--order 2 --delay 0");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string json = read_text(dir / "id" / "identification.json");
  EXPECT_TRUE(parses_strictly(dir / "id" / "identification.json")) << json;
  const std::size_t at = model_at(json, "wl");
  ASSERT_NE(at, std::string::npos);
  EXPECT_NE(json.find("\"poles_s\": [null", at), std::string::npos) << json;
  EXPECT_NE(json.find("a pole at z = 0 has no continuous-time equivalent", at), std::string::npos) << json;
  // And the user is told: a warning naming the pole.
  EXPECT_NE(r.output.find("warning: motor_wl.yaml: pole z = 0"), std::string::npos) << r.output;
}

void expect_order_one_delay_two(const std::string& test, double snr_db) {
  const auto dir = fresh_dir(test);
  const std::string log = write_log(
      dir, [](const std::vector<double>& u) { return first_order(u, 2); }, snr_db);
  const auto r = identify(log, dir / "id");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::cout << r.output;
  const std::string json = read_text(dir / "id" / "identification.json");
  EXPECT_TRUE(parses_strictly(dir / "id" / "identification.json"));
  for (const std::string name : {"wl", "wr", "motor"}) {
    const std::size_t at = model_at(json, name);
    ASSERT_NE(at, std::string::npos) << name;
    EXPECT_EQ(number_after(json, "order", at), 1.0) << name;
    EXPECT_EQ(number_after(json, "delay_ticks", at), 2.0) << name;
    const std::string file = name == "motor" ? "motor.yaml" : "motor_" + name + ".yaml";
    // The model file leaves the delay out: its step response is the motor's own, 1 - p^k (the
    // code before: the second tick of delay kept as a pole at z = 0, off by 1 - p = 0.181).
    const double diff = max_step_difference(load_motor_model((dir / "id" / file).string()), first_order_model());
    std::printf("%s: step response within %.2e of the true motor\n", file.c_str(), diff);
    EXPECT_LT(diff, 0.02) << file;
    // The note names every file's delay, and it is the delay that file's model was fitted with.
    EXPECT_NE(r.output.find(file + " 2 tick(s)"), std::string::npos) << r.output;
  }
  // The search is shown: a row per order, a column per delay, the criterion of each candidate.
  EXPECT_NE(r.output.find("order (1 to 3) and delay (0 to 5 ticks) chosen together"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("wl: chosen order 1, delay 2"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("warning:"), std::string::npos) << r.output;
}

TEST(IdentifyDoubts, AFirstOrderMotorBehindATwoTickDelayIsOrderOneWithDelayTwoNoiseFree) {
  // Noise free, order 2 with delay 2 is rank deficient (y(k-1) = p y(k-2) + b u(k-4)): the code
  // before skipped it without a word and kept delay 1 with a pole at z = 0 per wheel.
  expect_order_one_delay_two("doubts_delay2_clean", 0.0);
}

TEST(IdentifyDoubts, AFirstOrderMotorBehindATwoTickDelayIsOrderOneWithDelayTwoAt30dB) {
  expect_order_one_delay_two("doubts_delay2_30db", 30.0);
}

// The printed dynamics of model `name`: time constants (or wn and zeta of a complex pair), zeros
// (s) and DC gain, rebuilt as the continuous transfer function
//     K prod(1 - s / z_j) / D(s),  D = (1 + t1 s)(1 + t2 s)  or  (s^2 + 2 zeta wn s + wn^2) / wn^2,
// and held at Ts. An order-2 line only.
MotorModelParams rebuild_from_printed(const std::string& output, const std::string& name, bool complex_pair) {
  std::istringstream lines(output);
  std::string line;
  while (std::getline(lines, line))
    if (line.rfind(name + " ", 0) == 0) break;
  std::vector<double> taus, zeros;
  const std::regex tau_re("tau ([-+0-9.eE]+) s"), pair_re("wn ([-+0-9.eE]+) rad/s zeta ([-+0-9.eE]+)"),
      zero_re("zeros \\(s\\) ([^;]+);"), gain_re("DC gain ([-+0-9.eE]+)");
  for (auto it = std::sregex_iterator(line.begin(), line.end(), tau_re); it != std::sregex_iterator(); ++it)
    taus.push_back(std::stod((*it)[1]));
  std::smatch m;
  // "none", "-213.348", or either with "(1 beyond 1e+08 1/s)": zeros that far change the step
  // response by less than 1e-6 of its rate, left out of the rebuild as out of the printout.
  if (std::regex_search(line, m, zero_re) && m[1].str().rfind("none", 0) != 0) {
    std::istringstream z(m[1]);
    std::string item;
    while (std::getline(z, item, ','))
      if (item.find("beyond") == std::string::npos) zeros.push_back(std::stod(item));
  }
  EXPECT_LE(zeros.size(), 1u) << line;
  double a1 = 0.0, a0 = 0.0;  // D made monic: s^2 + a1 s + a0
  if (complex_pair) {
    EXPECT_TRUE(taus.empty()) << line;
    if (!std::regex_search(line, m, pair_re)) {
      ADD_FAILURE() << "no wn, zeta in: " << line;
      return MotorModelParams{};
    }
    const double wn = std::stod(m[1]), zeta = std::stod(m[2]);
    a1 = 2.0 * zeta * wn;
    a0 = wn * wn;
  } else {
    EXPECT_EQ(line.find("zeta"), std::string::npos) << "an overdamped motor has no wn, zeta: " << line;
    if (taus.size() != 2) {
      ADD_FAILURE() << "expected two time constants in: " << line;
      return MotorModelParams{};
    }
    const double t1 = taus[0], t2 = taus[1];
    a1 = (t1 + t2) / (t1 * t2);
    a0 = 1.0 / (t1 * t2);
  }
  if (!std::regex_search(line, m, gain_re)) {
    ADD_FAILURE() << "no DC gain in: " << line;
    return MotorModelParams{};
  }
  const double gain = std::stod(m[1]);
  // Numerator n1 s + n0 = K a0 (1 - s / z).
  const double n0 = gain * a0, n1 = zeros.empty() ? 0.0 : -gain * a0 / zeros[0];
  ContinuousMotorModel c;
  c.A = (Eigen::MatrixXd(2, 2) << 0.0, 1.0, -a0, -a1).finished();
  c.B = (Eigen::MatrixXd(2, 1) << 0.0, 1.0).finished();
  c.C = (Eigen::MatrixXd(1, 2) << n0, n1).finished();
  c.D = Eigen::MatrixXd::Zero(1, 1);
  return discretise_zoh(c, kTs);
}

void expect_overdamped_rebuilds(const std::string& test, double snr_db) {
  const auto dir = fresh_dir(test);
  const MotorModelParams truth = overdamped_model();
  const std::string log = write_log(
      dir, [&](const std::vector<double>& u) { return run_model(truth, u); }, snr_db);
  const auto r = identify(log, dir / "id");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::cout << r.output;
  const std::string json = read_text(dir / "id" / "identification.json");
  EXPECT_EQ(number_after(json, "order", model_at(json, "wl")), 2.0);
  const MotorModelParams fitted = load_motor_model((dir / "id" / "motor_wl.yaml").string());
  const MotorModelParams rebuilt = rebuild_from_printed(r.output, "wl", false);
  if (rebuilt.G.size() == 0) return;
  // Six significant digits printed: the rebuilt model is the fitted one to round-off of those.
  const double diff = max_step_difference(rebuilt, fitted);
  std::printf("step response of the model rebuilt from the printed line within %.2e of motor_wl.yaml\n", diff);
  EXPECT_LT(diff, 1e-3);
  // And the fitted model is the motor (noise free: to round-off; 40 dB: within 0.02).
  EXPECT_LT(max_step_difference(fitted, truth), snr_db > 0.0 ? 0.02 : 1e-6);
  // The JSON has no wn, zeta for real poles, and the time constants 1/24.17 and 1/76.21 s.
  const std::size_t at = model_at(json, "wl");
  EXPECT_NE(json.find("\"wn_radps\": null", at), std::string::npos) << json;
  EXPECT_NE(json.find("every pole is real: see time_constants_s", at), std::string::npos) << json;
}

TEST(IdentifyDoubts, AnOverdampedMotorIsPrintedAsTwoTimeConstantsThatRebuildTheFittedModel) {
  // The code before printed "wn 24.122, zeta 1.0000" (the slower real pole as wn), which rebuilds
  // a second-order motor 0.236 away in its step response.
  expect_overdamped_rebuilds("doubts_overdamped_clean", 0.0);
  expect_overdamped_rebuilds("doubts_overdamped_40db", 40.0);
}

TEST(IdentifyDoubts, ThePapersMotorIsPrintedAsWnAndZetaThatRebuildTheFittedModel) {
  // A complex pair is printed as wn and zeta (with the zero and the DC gain), and those rebuild
  // the written model: the paper's motor at 30 dB.
  const auto dir = fresh_dir("doubts_paper_rebuild");
  const std::string log = write_log(
      dir, [](const std::vector<double>& u) { return run_model(paper_motor_model(), u); }, 30.0);
  const auto r = identify(log, dir / "id");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const MotorModelParams rebuilt = rebuild_from_printed(r.output, "wl", true);
  if (rebuilt.G.size() == 0) return;
  const double diff = max_step_difference(rebuilt, load_motor_model((dir / "id" / "motor_wl.yaml").string()));
  std::printf("step response rebuilt from the printed wn, zeta within %.2e of motor_wl.yaml\n", diff);
  EXPECT_LT(diff, 1e-3);
}

TEST(IdentifyDoubts, OrderTwoGivenOnAFirstOrderMotorAt30dBFlagsWhatTheDataDoNotDetermine) {
  // The code before reported a phantom resonance (wn 314 rad/s, zeta 0.02-0.09) and no doubt.
  const auto dir = fresh_dir("doubts_overfit");
  const std::string log = write_log(
      dir, [](const std::vector<double>& u) { return first_order(u, 0); }, 30.0);
  const auto given = identify(log, dir / "given", "--order 2");
  ASSERT_EQ(given.exit_code, 0) << given.output;
  std::cout << given.output;
  const std::string json = read_text(dir / "given" / "identification.json");
  for (const std::string name : {"wl", "wr", "motor"}) {
    const std::size_t at = model_at(json, name);
    ASSERT_NE(at, std::string::npos);
    EXPECT_EQ(number_after(json, "order", at), 2.0) << "a given order is kept";
    // What the data do not determine is said in the JSON ...
    const std::size_t doubts = json.find("\"doubts\": [", at);
    ASSERT_NE(doubts, std::string::npos);
    EXPECT_NE(json.compare(doubts, 12, "\"doubts\": []"), 0) << name << ": no doubt in\n" << json;
    // Per wheel the phantom pole is a pole-zero pair whose parameters the covariance leaves open;
    // the shared model (both wheels' data) pins its parameters, and its doubt is the near
    // cancellation (measured: a pole at s = -8.36 1/s beside a zero at -8.42, 1.2 % of the response).
    if (name != "motor") {
      EXPECT_NE(json.find("\"undetermined\": [\"", at), std::string::npos) << name << "\n" << json;
    }
    // ... and on the terminal.
    const std::string file = name == "motor" ? "motor.yaml" : "motor_" + name + ".yaml";
    EXPECT_NE(given.output.find("warning: " + file + ": "), std::string::npos) << given.output;
    // The whole search is still run to check the given order: order 1 scores better.
    EXPECT_NE(
        given.output.find("warning: " + file + ": with the order and delay searched, order 1 delay 0 scores better"),
        std::string::npos)
        << given.output;
  }
  // Without --order the search takes order 1, the motor, with nothing to doubt.
  const auto searched = identify(log, dir / "searched");
  ASSERT_EQ(searched.exit_code, 0) << searched.output;
  const std::string json2 = read_text(dir / "searched" / "identification.json");
  for (const std::string name : {"wl", "wr", "motor"})
    EXPECT_EQ(number_after(json2, "order", model_at(json2, name)), 1.0) << name;
  EXPECT_EQ(searched.output.find("warning:"), std::string::npos) << searched.output;
  EXPECT_LT(max_step_difference(load_motor_model((dir / "searched" / "motor.yaml").string()), first_order_model()),
            0.02);
}

TEST(IdentifyDoubts, ALogWithAPeriodOf1e300IsRefusedInOneLine) {
  // The code before did not return (killed at 60 s): 1.5 s of step response is 1.5e300 samples.
  const auto dir = fresh_dir("doubts_tiny_period");
  std::ostringstream csv;
  csv << "t,ul,wl,ur,wr\n";
  // Noisy (30 dB), so that the code before got past the fit to the step response (noise-free, it
  // stopped earlier: order 2 rank deficient).
  const std::vector<double> u = prbs_input(0);
  std::vector<double> y = first_order(u, 0);
  add_noise(y, 30.0, 13);
  for (std::size_t k = 0; k < kRows; ++k)
    csv << number_to_text(static_cast<double>(k) * 1e-300) << "," << u[k] << "," << number_to_text(y[k]) << "," << u[k]
        << "," << number_to_text(y[k]) << "\n";
  const std::string log = write_text(dir / "log.csv", csv.str());
  const auto r = identify(log, dir / "id");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << "one line: " << r.output;
  // The mean step of t is printed as computed (9.999999999999999e-301).
  EXPECT_TRUE(std::regex_search(r.output, std::regex("^" + std::regex_replace(log, std::regex("[.]"), "[.]") +
                                                     ": column 't': sample time [0-9.e-]+ s, outside 1e-05 to 10 s")))
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "id"));
  const auto given = identify(log, dir / "id", "--period 1e-300");
  EXPECT_EQ(given.exit_code, 2) << given.output;
  EXPECT_EQ(given.output, "--period 1e-300: expected a sample time from 1e-05 to 10 s\n");
}

TEST(IdentifyDoubts, ALogOfMoreThanAMillionRowsIsRefusedInOneLine) {
  // The code before ran 10 million rows past 120 s with no word; a million and one rows (8 MB
  // here) are refused once the reader passes the millionth.
  const auto dir = fresh_dir("doubts_long_log");
  {
    std::ofstream f(dir / "log.csv");
    f << "ul,wl,ur,wr\n";
    for (int k = 0; k <= 1000000; ++k) f << (k % 3 ? "1,0,1,0\n" : "0,1,0,1\n");
  }
  const std::string log = (dir / "log.csv").string();
  const auto r = identify(log, dir / "id", "--period 0.01");
  EXPECT_EQ(r.exit_code, 2) << r.output.substr(0, 2000);
  EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << "one line: " << r.output.substr(0, 2000);
  EXPECT_EQ(r.output.rfind(log + ": too long: more than 1000000 data rows", 0), 0u) << r.output.substr(0, 2000);
  EXPECT_FALSE(fs::exists(dir / "id"));
}

TEST(IdentifyDoubts, ALongLogGetsProgressLinesOnStderrWithTheTimeSoFarAndToGo) {
  // 100000 rows (16.7 min at 10 ms) is where progress lines start. Order and delay are given
  // (the check of a given pair still fits the whole grid: about 8 s here).
  const auto dir = fresh_dir("doubts_progress");
  std::ostringstream csv;
  csv << "ul,wl,ur,wr\n";
  ExcitationSignal s(ExcitationParams{}, kTs);
  std::vector<double> ul, ur;
  for (std::int64_t k = 0; k < 100000; ++k) {
    const WheelSpeeds w = s.at_tick(k);
    ul.push_back(w.left);
    ur.push_back(w.right);
  }
  std::vector<double> wl = first_order(ul, 0), wr = first_order(ur, 0);
  add_noise(wl, 30.0, 21);
  add_noise(wr, 30.0, 22);
  for (std::size_t k = 0; k < ul.size(); ++k)
    csv << ul[k] << "," << number_to_text(wl[k]) << "," << ur[k] << "," << number_to_text(wr[k]) << "\n";
  const std::string log = write_text(dir / "log.csv", csv.str());
  const auto r = identify(log, dir / "id", "--period 0.01 --order 1 --delay 0 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.rfind("identify " + log + ": 100000 rows x 2 channel(s): fitting", 0), 0u) << r.output;
  for (const std::string name : {"wl", "wr", "motor"})
    EXPECT_TRUE(std::regex_search(
        r.output, std::regex("identify: model " + name + " done, [0-9.]+ s elapsed, about [0-9]+ s to go\n")))
        << r.output;
}

}  // namespace
}  // namespace trackbench
