// Verdicts that say how much (docs/experiments.md, "Verdicts"), through `trackbench experiment`
// on the shipped robustness experiment, screened on the kinematic plant.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli_helpers.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

using testing::fresh_dir;
using testing::read_text;
using testing::run_cli;

const std::string kRobustness = trackbench::testing::source_dir() + "/scenarios/experiments/table1_robustness.yaml";

// paired.csv as {metric: {column: value}} for the one pair (polar, lqr) of the one grid point.
std::map<std::string, std::map<std::string, std::string>> paired(const std::filesystem::path& dir) {
  // One row a line: the words hold commas (quoted) but no line breaks.
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(read_text(dir / "paired.csv"));
  for (std::string line; std::getline(in, line);) rows.push_back(testing::csv_fields(line));
  std::map<std::string, std::map<std::string, std::string>> out;
  const auto& header = rows.at(0);
  const auto metric = std::find(header.begin(), header.end(), "metric") - header.begin();
  for (std::size_t r = 1; r < rows.size(); ++r)
    for (std::size_t c = 0; c < header.size() && c < rows[r].size(); ++c) out[rows[r][metric]][header[c]] = rows[r][c];
  return out;
}

TEST(VerdictCli, FourTrialsNeverNameABetterEntry) {
  // Issue 18: with 4 trials the exact Wilcoxon p cannot go below 2 / 2^4 = 0.125, yet the verdict
  // said "lqr better" wherever the bootstrap interval excluded zero.
  const auto dir = fresh_dir("verdict_four");
  const auto r = run_cli("experiment " + kRobustness + " --quiet -j 2 --out " + dir.string() +
                         " --set plant.model=kinematic --set duration_s=40 --set experiment.trials=4");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto p = paired(dir);
  for (const char* m : {"max_error_norm_m", "rms_error_m", "run_max_error_norm_m", "control_effort"}) {
    ASSERT_TRUE(p.count(m)) << m;
    EXPECT_EQ(p.at(m).at("n"), "4") << m;
    EXPECT_EQ(p.at(m).at("verdict"), "inconclusive") << m << ": " << p.at(m).at("words");
    EXPECT_GE(std::stod(p.at(m).at("wilcoxon_p")), 0.125 - 1e-12) << m;
  }
}

TEST(VerdictCli, ASettlingTimeThatNeverCameIsComparedAsCensoredAndSaidInWords) {
  // Polar has no feedforward: it lags the circle by v_r / k_rho = 0.157 m for good, outside the
  // 5 cm band, so it never settles; lqr_tracking settles in every trial. Issue 18: paired.csv said
  // "too few trials" for the largest difference between them.
  const auto dir = fresh_dir("verdict_censored");
  const auto r = run_cli("experiment " + kRobustness + " -j 2 --out " + dir.string() +
                         " --set plant.model=kinematic --set duration_s=60 --set experiment.trials=8");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto p = paired(dir).at("settling_time_s");
  EXPECT_EQ(p.at("kind"), "censored");
  EXPECT_EQ(p.at("n"), "8");
  EXPECT_EQ(p.at("verdict"), "lqr better") << p.at("words");
  EXPECT_NE(p.at("words").find("polar settled in 0/8, lqr in 8/8"), std::string::npos) << p.at("words");
  // 8 discordant pairs, all one way: McNemar's exact p = 2 / 2^8.
  EXPECT_NEAR(std::stod(p.at("mcnemar_p")), 2.0 / 256.0, 1e-12);
  // The command prints it.
  EXPECT_NE(r.output.find("settling_time_s over 8 paired trials: lqr better: polar settled in 0/8, lqr in 8/8"),
            std::string::npos)
      << r.output;
}

TEST(VerdictCli, TheSmallestDifferenceThatMattersIsInExperimentJsonAndABadOneIsRefused) {
  const auto dir = fresh_dir("verdict_min_effect");
  const auto r = run_cli("experiment " + kRobustness + " --quiet --no-stats --out " + dir.string() +
                         " --set plant.model=kinematic --set duration_s=2 --set experiment.trials=1"
                         " --set experiment.min_effect.max_error_norm_m=0.004");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string json = read_text(dir / "experiment.json");
  EXPECT_NE(json.find("{\"name\": \"max_error_norm_m\", \"unit\": \"m\", \"kind\": \"lower\", \"min_effect\": 0.004}"),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("{\"name\": \"max_heading_error_rad\", \"unit\": \"rad\", \"kind\": \"lower\", \"min_effect\": "
                      "0.01}"),
            std::string::npos);
  EXPECT_NE(json.find("{\"name\": \"final_x_m\", \"unit\": \"m\", \"kind\": \"described\", \"min_effect\": null}"),
            std::string::npos);
  for (const auto& [set, message] :
       std::map<std::string, std::string>{{"final_x_m=1", "is not compared by its size (described)"},
                                          {"max_error_norm_m=-1", "expected a number > 0 (in m)"},
                                          {"no_such_metric=1", "no such metric"}}) {
    const auto bad = run_cli("experiment " + kRobustness + " --quiet --out " + (dir / "bad").string() +
                             " --set experiment.min_effect." + set);
    EXPECT_EQ(bad.exit_code, 2) << bad.output;
    EXPECT_NE(bad.output.find("experiment.min_effect." + set.substr(0, set.find('=')) + ": " + message),
              std::string::npos)
        << bad.output;
    EXPECT_EQ(std::count(bad.output.begin(), bad.output.end(), '\n'), 1) << bad.output;
  }
}

}  // namespace
}  // namespace trackbench
