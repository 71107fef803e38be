// Experiments through the command line: `trackbench experiment FILE` and `trackbench merge`.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

#include "cli_helpers.h"

namespace trackbench {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::read_text;
using testing::run_cli;
using testing::write_text;

// trials.csv as columns of text.
std::map<std::string, std::vector<std::string>> read_columns(const fs::path& csv) {
  std::istringstream in(read_text(csv));
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> names = testing::csv_fields(line);
  std::map<std::string, std::vector<std::string>> cols;
  while (std::getline(in, line)) {
    const std::vector<std::string> fields = testing::csv_fields(line);
    for (std::size_t i = 0; i < names.size(); ++i) cols[names[i]].push_back(i < fields.size() ? fields[i] : "");
  }
  return cols;
}

std::vector<double> numbers(const std::vector<std::string>& text) {
  std::vector<double> out;
  for (const auto& t : text) out.push_back(std::stod(t));
  return out;
}

double mean_of(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size()); }
double std_of(const std::vector<double>& v) {
  const double m = mean_of(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

// Two controllers on a short circle, a grid of two speeds and three draws: small enough for CI.
const char* kPaired =
    "duration_s: 2\n"
    "initial_pose: {x: 1.0, y: 0.0, theta: 0.0}\n"
    "reference: {type: circle, radius_m: 1.0, center: [0, 0], period_s: 50, direction: ccw}\n"
    "inner_loop: {name: lqr_servo, q: 0.98, r: 30.2}\n"
    "noise: {pose_xy_std_m: 0.005}\n"
    "compare:\n"
    "  - {name: polar, controller: {name: polar}}\n"
    "  - {name: kanayama, controller: {name: kanayama}}\n"
    "experiment:\n"
    "  trials: 6\n"
    "  seed: 3\n"
    "  grid:\n"
    "    reference.period_s: [50, 100]\n"
    "  draws:\n"
    "    initial_pose.y: {dist: normal, mean: 0, std: 0.05}\n"
    "    physics.wheel_friction: {dist: uniform, low: 0.8, high: 1.2}\n"
    "    polar.controller.k_rho: {dist: uniform, low: 0.15, high: 0.3}\n";

TEST(Experiment, TrialsAreByteIdenticalForAnyNumberOfWorkersShardsAndInterruptions) {
  const auto dir = fresh_dir("experiment_determinism");
  const std::string path = write_text(dir / "e.yaml", kPaired);
  ASSERT_EQ(run_cli("experiment " + path + " -q --out " + (dir / "one").string() + " -j 1").exit_code, 0);
  const auto two = run_cli("experiment " + path + " -q --out " + (dir / "two").string() + " -j 2");
  ASSERT_EQ(two.exit_code, 0) << two.output;
  const std::string trials = read_text(dir / "one" / "trials.csv");
  // Header + 2 grid points x 6 trials x 2 entries.
  EXPECT_EQ(std::count(trials.begin(), trials.end(), '\n'), 1 + 24);
  EXPECT_EQ(trials, read_text(dir / "two" / "trials.csv"));
  for (const char* f : {"summary.csv", "paired.csv", "sensitivity.csv", "summary.md"})
    EXPECT_EQ(read_text(dir / "one" / f), read_text(dir / "two" / f)) << f;

  // Three shards, in any order, merged.
  for (const char* s : {"2", "0", "1"}) {
    const auto r = run_cli("experiment " + path + " -q --out " + (dir / ("s" + std::string(s))).string() + " --shard " + s + "/3");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_FALSE(fs::exists(dir / ("s" + std::string(s)) / "trials.csv"));  // a shard alone is not the whole
  }
  auto r = run_cli("merge " + (dir / "s0").string() + " " + (dir / "s1").string() + " --out " + (dir / "m1").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "merge: 4 of 12 cells are in none of the folders (first: c00000002); rerun the shards that "
                      "hold them (a rerun resumes)\n");
  r = run_cli("merge " + (dir / "s0").string() + " " + (dir / "s1").string() + " " + (dir / "s2").string() + " -q --out " +
              (dir / "merged").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(trials, read_text(dir / "merged" / "trials.csv"));
  for (const char* f : {"experiment.json", "summary.csv", "paired.csv", "sensitivity.csv"})
    EXPECT_EQ(read_text(dir / "one" / f), read_text(dir / "merged" / f)) << f;

  // A rerun resumes: missing cells and a half-written one (a .tmp) are run again, the rest kept.
  fs::remove(dir / "two" / "cells" / "c00000004.csv");
  fs::remove(dir / "two" / "cells" / "c00000009.csv");
  fs::remove(dir / "two" / "trials.csv");
  write_text(dir / "two" / "cells" / ".c00000010.csv.tmp", "0,half");
  r = run_cli("experiment " + path + " --no-stats --out " + (dir / "two").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("12 cells in " + (dir / "two").string() + " (2 run now, 10 already there)"), std::string::npos) << r.output;
  EXPECT_EQ(trials, read_text(dir / "two" / "trials.csv"));
}

TEST(Experiment, EveryEntrySeesTheSameDrawsInATrialAndATrialsDrawsDependOnItsIndexOnly) {
  const auto dir = fresh_dir("experiment_crn");
  const std::string path = write_text(dir / "e.yaml", kPaired);
  ASSERT_EQ(run_cli("experiment " + path + " -q --no-stats --out " + (dir / "six").string()).exit_code, 0);
  auto cols = read_columns(dir / "six" / "trials.csv");
  ASSERT_EQ(cols["entry"].size(), 24u);
  for (std::size_t i = 0; i < 24; i += 2) {
    EXPECT_EQ(cols["entry"][i], "polar");
    EXPECT_EQ(cols["entry"][i + 1], "kanayama");
    for (const char* key : {"trial", "seed", "reference.period_s", "initial_pose.y", "physics.wheel_friction"})
      EXPECT_EQ(cols[key][i], cols[key][i + 1]) << key << " row " << i;
  }
  // The same trial index draws the same values at every grid point, and with more trials.
  for (std::size_t i = 0; i < 12; ++i) EXPECT_EQ(cols["initial_pose.y"][i], cols["initial_pose.y"][i + 12]);
  const auto r = run_cli("experiment " + path + " -q --no-stats --set duration_s=1 --out " + (dir / "more").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto more = read_columns(dir / "more" / "trials.csv");
  EXPECT_EQ(more["initial_pose.y"], cols["initial_pose.y"]);  // duration is no part of the draws
  // The draw addressed to one run shows in every row (it is the trial's), and reaches that run only.
  const std::string polar = read_text(dir / "six" / "cells" / "c00000000.csv");
  EXPECT_NE(polar.find(",polar,"), std::string::npos);
}

TEST(Experiment, SetReachesTheExperimentBlockToo) {
  // Before, `--set experiment.trials=2` was silently ignored: the block was read from the file.
  const auto dir = fresh_dir("experiment_set_block");
  const std::string path = write_text(dir / "e.yaml", kPaired);
  const auto r = run_cli("experiment " + path + " -q --no-stats --set experiment.trials=2 --set duration_s=0.5 "
                         "--set experiment.draws.initial_pose.y.std=0 --set experiment.grid.reference.period_s=[80] "
                         "--out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto cols = read_columns(dir / "out" / "trials.csv");
  EXPECT_EQ(cols.at("entry").size(), 4u);  // 1 grid point x 2 trials x 2 entries
  EXPECT_EQ(cols.at("initial_pose.y"), std::vector<std::string>(4, "0"));
  EXPECT_EQ(cols.at("reference.period_s"), std::vector<std::string>(4, "80"));
}

TEST(Experiment, DrawsFollowTheirDistributions) {
  // 400 trials of a one-tick run. Tolerances are 4 standard errors of each estimate.
  const auto dir = fresh_dir("experiment_distributions");
  const std::string path = write_text(
      dir / "d.yaml",
      "duration_s: 0.01\nexperiment:\n  trials: 400\n  seed: 11\n  draws:\n"
      "    initial_pose.x: {dist: normal, mean: 1, std: 0.5}\n"
      "    initial_pose.y: {dist: uniform, low: -1, high: 2}\n"
      "    initial_pose.theta: {dist: truncated_normal, mean: 0, std: 1, low: -0.5, high: 1.5}\n"
      "    reference.radius_m: {dist: log_uniform, low: 0.1, high: 10}\n"
      "    noise.pose_xy_std_m: {dist: choice, values: [0, 0.01, 0.02]}\n"
      "    physics.substeps: {dist: uniform_int, low: 2, high: 4}\n");
  const auto r = run_cli("experiment " + path + " -q --no-stats --out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto cols = read_columns(dir / "out" / "trials.csv");
  const auto x = numbers(cols["initial_pose.x"]);
  ASSERT_EQ(x.size(), 400u);
  EXPECT_NEAR(mean_of(x), 1.0, 4 * 0.5 / 20);
  EXPECT_NEAR(std_of(x), 0.5, 4 * 0.5 / std::sqrt(2.0 * 399));
  const auto y = numbers(cols["initial_pose.y"]);
  EXPECT_GE(*std::min_element(y.begin(), y.end()), -1.0);
  EXPECT_LT(*std::max_element(y.begin(), y.end()), 2.0);
  EXPECT_NEAR(mean_of(y), 0.5, 4 * 3.0 / std::sqrt(12.0) / 20);
  const auto th = numbers(cols["initial_pose.theta"]);
  EXPECT_GE(*std::min_element(th.begin(), th.end()), -0.5);
  EXPECT_LE(*std::max_element(th.begin(), th.end()), 1.5);
  // The mean of N(0,1) truncated to [-0.5, 1.5]: (phi(-0.5) - phi(1.5)) / (Phi(1.5) - Phi(-0.5))
  // = (0.35207 - 0.12952) / (0.93319 - 0.30854) = 0.3563, its std about 0.55.
  EXPECT_NEAR(mean_of(th), 0.3563, 4 * 0.55 / 20);
  std::vector<double> log_r;
  for (double v : numbers(cols["reference.radius_m"])) log_r.push_back(std::log10(v));
  EXPECT_NEAR(mean_of(log_r), 0.0, 4 * (2.0 / std::sqrt(12.0)) / 20);  // log10 uniform on [-1, 1]
  std::map<std::string, int> counts;
  for (const auto& c : cols["noise.pose_xy_std_m"]) ++counts[c];
  EXPECT_EQ(counts.size(), 3u);
  for (const auto& [value, n] : counts) EXPECT_NEAR(n, 400.0 / 3, 4 * std::sqrt(400 * (1.0 / 3) * (2.0 / 3))) << value;
  std::set<std::string> substeps(cols["physics.substeps"].begin(), cols["physics.substeps"].end());
  EXPECT_EQ(substeps, (std::set<std::string>{"2", "3", "4"}));
  // Every run took its drawn values (none was refused as invalid).
  EXPECT_EQ(cols["status"], std::vector<std::string>(400, "completed"));
}

TEST(Experiment, AGridIsTheCartesianProductOfListsRangesAndListValuedKeys) {
  const auto dir = fresh_dir("experiment_grid");
  const std::string path = write_text(dir / "g.yaml",
                                      "duration_s: 0.01\nexperiment:\n  grid:\n"
                                      "    reference.radius_m: {from: 0.1, to: 10, steps: 3, scale: log}\n"
                                      "    initial_pose.x: {from: 0, to: 1, steps: 2}\n"
                                      "    disturbance.push_force_N: [[0, 10], [0, 20]]\n");
  const auto r = run_cli("experiment " + path + " -q --no-stats --out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string trials = read_text(dir / "out" / "trials.csv");
  EXPECT_EQ(std::count(trials.begin(), trials.end(), '\n'), 1 + 12);
  // The last axis varies fastest; list values are quoted (they hold commas).
  EXPECT_NE(trials.find("\n0,0,0,"), std::string::npos);
  EXPECT_NE(trials.find(",0.1,0,\"[0, 10]\",completed,"), std::string::npos) << trials;
  EXPECT_NE(trials.find(",0.1,0,\"[0, 20]\",completed,"), std::string::npos);
  EXPECT_NE(trials.find(",10,1,\"[0, 20]\",completed,"), std::string::npos);
  // The log midpoint of 0.1 and 10 is 1 (to rounding).
  const auto cols = read_columns(dir / "out" / "trials.csv");
  EXPECT_NEAR(std::stod(cols.at("reference.radius_m")[4]), 1.0, 1e-15);
  EXPECT_EQ(cols.at("disturbance.push_force_N")[11], "[0, 20]");
}

TEST(Experiment, KeepsTheLogsOfTheFailedRunsOnlyWhenAskedTo) {
  // An unstable motor in a third of the trials: its runs go non-finite and stop with non_finite.
  const auto dir = fresh_dir("experiment_keep_failed");
  const std::string path = write_text(dir / "k.yaml",
                                      "duration_s: 15\ncontroller: {name: polar}\nmotor: {allow_unstable: true}\nexperiment:\n  trials: 6\n  seed: 5\n"
                                      "  keep_logs: failed\n  draws:\n"
                                      "    motor.G: {dist: choice, values: [[[0.9, 0], [0, 0.9]], [[2, 0], [0, 2]]]}\n"
                                      "    motor.H: {dist: choice, values: [[0.1, 0]]}\n");
  const auto r = run_cli("experiment " + path + " -q --out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto cols = read_columns(dir / "out" / "trials.csv");
  int failed = 0;
  for (std::size_t i = 0; i < cols.at("status").size(); ++i) {
    const bool unstable = cols.at("motor.G")[i] == "[[2, 0], [0, 2]]";
    const std::string status = cols.at("status")[i];
    EXPECT_EQ(status, unstable ? "non_finite" : "completed") << i;
    char cell[32];
    std::snprintf(cell, sizeof cell, "c%08zu", i);
    EXPECT_EQ(fs::exists(dir / "out" / "runs" / cell / "k" / "trajectory.csv"), unstable) << cell;
    failed += unstable;
  }
  EXPECT_GT(failed, 0);
  EXPECT_LT(failed, 6);
  EXPECT_NE(read_text(dir / "out" / "summary.csv").find(",k,max_error_norm_m," + std::to_string(6 - failed) + "," +
                                                          std::to_string(failed) + ","),
            std::string::npos);
}

TEST(Experiment, BadBlocksAreOneLineErrorsNamingFileLineAndKeyWithNothingWritten) {
  const auto dir = fresh_dir("experiment_errors");
  struct Case {
    std::string block, message;
  };
  const std::vector<Case> cases = {
      {"  draws:\n    initial_pose.x: {dist: gamma}\n",
       ":4: experiment.draws.initial_pose.x.dist: unknown distribution 'gamma' (known: uniform, uniform_int, normal, "
       "truncated_normal, log_uniform, choice)"},
      {"  trials: 0\n", ":3: experiment.trials: expected a whole number in [1, 10000000], got 0"},
      {"  draws:\n    seed: {dist: uniform, low: 0, high: 1}\n",
       ":4: experiment.draws.seed: the runs' seed comes from experiment.seed and the trial"},
      {"  grid:\n    initial_pose.x: {from: 0, to: 1}\n", ":4: experiment.grid.initial_pose.x.steps: required key is missing"},
      {"  draws:\n    initial_pose.x: {dist: truncated_normal, mean: 0, std: 1, low: 5, high: 6}\n",
       ":4: experiment.draws.initial_pose.x: [low, high] holds less than 0.1 % of the normal's mass (2.856649842231107e-07)"},
      {"  tirals: 3\n", ":3: experiment.tirals: unknown key (known: draws, grid, keep_logs, min_effect, seed, trials)"},
  };
  for (const auto& c : cases) {
    const std::string path = write_text(dir / "bad.yaml", "duration_s: 1\nexperiment:\n" + c.block);
    const auto r = run_cli("experiment " + path + " --out " + (dir / "out").string());
    EXPECT_EQ(r.exit_code, 2) << c.block;
    EXPECT_EQ(r.output, path + c.message + "\n");
    EXPECT_FALSE(fs::exists(dir / "out"));
  }
  // A key that a run cannot take is found on the first cell, with the block's line.
  const std::string path = write_text(dir / "bad.yaml", "duration_s: 1\nexperiment:\n  draws:\n"
                                                        "    controller.k_rho: {dist: uniform, low: 0.1, high: 0.2}\n");
  const auto r = run_cli("experiment " + path + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output.rfind(path + ":4: experiment.draws.controller.k_rho = 0.1", 0), 0u) << r.output;
  EXPECT_NE(r.output.find(": controller.k_rho: unknown key (known: name, mode, schedule, ramp_s)"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  // Resuming into a folder of another experiment is refused.
  const std::string good = write_text(dir / "good.yaml", "duration_s: 0.01\nexperiment: {trials: 2}\n");
  ASSERT_EQ(run_cli("experiment " + good + " -q --no-stats --out " + (dir / "taken").string()).exit_code, 0);
  const auto again = run_cli("experiment " + good + " -q --no-stats --set duration_s=0.02 --out " + (dir / "taken").string());
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_EQ(again.output, "--out " + (dir / "taken").string() +
                              ": holds the results of another experiment (its experiment.json differs); choose another "
                              "folder or remove it\n");
}

TEST(Experiment, ThePairedVerdictNamesTheBetterControllerOnlyWhereTheIntervalExcludesZero) {
  const auto dir = fresh_dir("experiment_verdict");
  const std::string path = write_text(dir / "e.yaml", kPaired);
  const auto r = run_cli("experiment " + path + " --out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Kanayama (feedforward of the reference twist) lags far less than the polar law on this circle.
  EXPECT_NE(r.output.find("polar vs kanayama at reference.period_s=50, max_error_norm_m over 6 paired trials: kanayama "
                          "better by more than 0.001 m: mean polar - kanayama = "),
            std::string::npos)
      << r.output;
  const std::string paired = read_text(dir / "out" / "paired.csv");
  EXPECT_EQ(paired.rfind("grid_point,reference.period_s,a,b,metric,kind,n,mean_diff,ci95_low,ci95_high,wilcoxon_p,tost_p,"
                         "mcnemar_p,effect_size,ratio_of_means,min_effect,trials_to_resolve,verdict,words\n",
                         0),
            0u)
      << paired;
  // The exact Wilcoxon p-value of 6 differences all of one sign: 2 / 2^6, the least p six trials
  // can give, and below 0.05: the test agrees with the interval.
  const auto row = paired.find("\n0,50,polar,kanayama,max_error_norm_m,lower,6,");
  ASSERT_NE(row, std::string::npos) << paired;
  const std::string line = paired.substr(row + 1, paired.find('\n', row + 1) - row - 1);
  EXPECT_NE(line.find(",0.03125,"), std::string::npos) << line;
  EXPECT_NE(line.find(",kanayama better,"), std::string::npos) << line;
  for (const char* plot : {"box_max_error_norm_m.png", "box_max_error_norm_m.svg", "ecdf_max_error_norm_m.png",
                           "vs_initial_pose.y.png"})
    EXPECT_TRUE(fs::exists(dir / "out" / "plots" / plot)) << plot;
}

}  // namespace
}  // namespace trackbench
