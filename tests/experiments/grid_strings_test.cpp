// A string in an experiment's grid reaches each run as written, not read again as YAML.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "cli_helpers.h"

namespace trackbench {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::read_text;
using testing::run_cli;
using testing::write_text;


TEST(ExperimentStrings, EveryStringOfAGridReachesItsRunAsWrittenAndTrialsCsvRecordsIt) {
  // Each is a valid YAML string that reads as something else when its text is parsed again: a
  // mapping, a broken list, a broken quote, a null (twice), a broken mapping, a comment, quotes.
  const std::vector<std::string> written = {"a: b", "[1", "'q", "null", "~", "{a", "x #comment", "\"quoted\""};
  const auto dir = fresh_dir("experiment_string_grid");
  const std::string path = write_text(dir / "s.yaml",
                                      "duration_s: 0.05\nexperiment:\n  keep_logs: all\n"
                                      "  grid: {description: [\"a: b\", \"[1\", \"'q\", \"null\", \"~\", \"{a\", \"x "
                                      "#comment\", \"\\\"quoted\\\"\"]}\n");
  const auto r = run_cli("experiment " + path + " -q --no-stats --out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string trials = read_text(dir / "out" / "trials.csv");
  ASSERT_EQ(trackbench::testing::count_lines(trials), 1u + written.size()) << trials;
  // The resolved scenario writes a string double-quoted, '"' escaped.
  const std::vector<std::string> resolved = {"\"a: b\"", "\"[1\"", "\"'q\"",         "\"null\"",
                                             "\"~\"",    "\"{a\"", "\"x #comment\"", "\"\\\"quoted\\\"\""};
  const std::vector<std::string> recorded = {"a: b", "[1", "'q", "null", "~", "{a", "x #comment", "\"\"\"quoted\"\"\""};
  for (std::size_t i = 0; i < written.size(); ++i) {
    char cell[32];
    std::snprintf(cell, sizeof cell, "c%08zu", i);
    // The row: cell, grid_point, trial, seed, entry, then the value (RFC 4180) and the status.
    EXPECT_NE(trials.find("\n" + std::to_string(i) + "," + std::to_string(i) + ",0,"), std::string::npos);
    EXPECT_NE(trials.find(",s," + recorded[i] + ",completed,"), std::string::npos) << written[i] << "\n" << trials;
    const std::string yaml = read_text(dir / "out" / "runs" / cell / "s" / "scenario.resolved.yaml");
    EXPECT_NE(yaml.find("\ndescription: " + resolved[i] + "\n"), std::string::npos) << written[i] << "\n" << yaml;
  }
}

}  // namespace
}  // namespace trackbench
