#include <gtest/gtest.h>

#include <algorithm>

#include "cli_helpers.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

using testing::fresh_dir;
using testing::read_text;
using testing::run_cli;

const std::string kTable1 = trackbench::testing::source_dir() + "/scenarios/paper/table1.yaml";

// Table I's file with a shorter run written into it: a file of its own whose paper_reference
// vouches for its own setup (a --set that changes it drops the paper's figures: see below).
std::string short_table1(const std::filesystem::path& dir, const std::string& duration) {
  std::string text = read_text(kTable1);
  const std::string from = "duration_s: 200\n";
  text.replace(text.find(from), from.size(), "duration_s: " + duration + "\n");
  return testing::write_text(dir / "table1_short.yaml", text);
}

TEST(Compare, WritesEachRunAndTheComparisonFilesWithThePaperBesideOurs) {
  const auto dir = fresh_dir("compare_files");
  const auto r = run_cli("compare " + short_table1(dir, "5") + " --out " + dir.string() + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* run : {"polar", "lqr"})
    for (const char* f : {"trajectory.csv", "metrics.json", "scenario.resolved.yaml"})
      EXPECT_TRUE(std::filesystem::exists(dir / run / f)) << run << "/" << f;
  const std::string csv = read_text(dir / "comparison.csv");
  EXPECT_EQ(csv.rfind("name,max_error_norm_m,rms_error_m,max_abs_ex_m,max_abs_ey_m,max_abs_ex_pct,max_abs_ey_pct,axis_max_norm_m,", 0), 0u) << csv;
  EXPECT_NE(csv.find("\npolar,"), std::string::npos);
  EXPECT_NE(csv.find("\nlqr,"), std::string::npos);
  const std::string md = read_text(dir / "comparison.md");
  EXPECT_NE(md.find("| metric | polar | polar (paper) | lqr | lqr (paper) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| axis_max_norm_m |"), std::string::npos);
  EXPECT_NE(md.find("| 0.198 |"), std::string::npos);
  EXPECT_NE(read_text(dir / "comparison.json").find("\"paper_reference\": {\"lqr\": {\"run_axis_max_norm_m\": 0.144"), std::string::npos);
}

TEST(Compare, ThePapersFiguresAreLeftOutBesideARunWhoseSetupAnOverrideChangedAndTheKeysAreNamed) {
  // Issue 18: `--set duration_s=20` printed polar's 8.2 % beside the paper's 15.08 % of a 200 s run.
  const auto dir = fresh_dir("compare_not_the_paper");
  const auto r = run_cli("compare " + kTable1 + " --out " + dir.string() +
                         " --quiet --set duration_s=20 --set plant.model=kinematic --set output.trajectory=false");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string md = read_text(dir / "comparison.md");
  EXPECT_EQ(md.find("(paper)"), std::string::npos) << md;
  EXPECT_EQ(md.find("15.08"), std::string::npos) << md;
  EXPECT_NE(md.find("The paper's figures for polar are left out: its setup is not the paper's (duration_s 20 (the "
                    "paper's 200)"),
            std::string::npos)
      << md;
  // One line per run on stderr, naming each key that differs (output.* changes no result: not named).
  for (const char* run : {"polar", "lqr"}) {
    const std::string line = "trackbench compare: run '" + std::string(run) +
                             "': the paper's figures are left out, its setup is not the paper's: ";
    const auto at = r.output.find(line);
    ASSERT_NE(at, std::string::npos) << r.output;
    const std::string rest = r.output.substr(at, r.output.find('\n', at) - at);
    EXPECT_NE(rest.find("duration_s 20 (the paper's 200)"), std::string::npos) << rest;
    EXPECT_NE(rest.find("plant.model kinematic (the paper's bullet)"), std::string::npos) << rest;
    EXPECT_EQ(rest.find("output."), std::string::npos) << rest;
  }
  const std::string json = read_text(dir / "comparison.json");
  EXPECT_EQ(json.find("\"paper_reference\": {"), std::string::npos) << json;
  EXPECT_NE(json.find("\"paper_reference_left_out\": {\"lqr\": [\"duration_s 20 (the paper's 200)\""), std::string::npos)
      << json;
}

TEST(Compare, AnOverrideThatChangesNoResultKeepsThePapersFigures) {
  const auto dir = fresh_dir("compare_paper_kept");
  const auto r = run_cli("compare " + short_table1(dir, "2") + " --out " + dir.string() +
                         " --quiet --set output.trajectory=false --set description=again");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(read_text(dir / "comparison.md").find("| metric | polar | polar (paper) | lqr | lqr (paper) |"),
            std::string::npos);
  EXPECT_EQ(r.output.find("left out"), std::string::npos) << r.output;
}

TEST(Compare, ParallelRunsGiveTheSameLogsAsOneAtATime) {
  const auto one = fresh_dir("compare_serial"), two = fresh_dir("compare_parallel");
  ASSERT_EQ(run_cli("compare " + kTable1 + " --out " + one.string() + " --quiet --jobs 1 --set duration_s=10").exit_code, 0);
  ASSERT_EQ(run_cli("compare " + kTable1 + " --out " + two.string() + " --quiet --jobs 2 --set duration_s=10").exit_code, 0);
  for (const char* run : {"polar", "lqr"}) {
    const std::string a = read_text(one / run / "trajectory.csv");
    EXPECT_GT(a.size(), 1000u);
    EXPECT_EQ(a, read_text(two / run / "trajectory.csv")) << run;
  }
}

TEST(Compare, RefusesAPaperReferenceToAnUnknownRun) {
  const auto dir = fresh_dir("compare_bad_ref");
  const std::string path = testing::write_text(dir / "bad.yaml",
                                               "duration_s: 1\ncompare:\n  - {name: a, controller: {name: polar}}\n"
                                               "paper_reference:\n  b: {axis_max_norm_m: 0.1}\n");
  const auto r = run_cli("compare " + path + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, path + ":5: paper_reference.b: no run of this name in compare\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(Compare, RefusesAnImpossibleGainNamingTheKey) {
  const auto dir = fresh_dir("compare_bad_gain");
  const std::string path = testing::write_text(dir / "bad.yaml",
                                               "duration_s: 1\ncompare:\n  - name: a\n    controller: {name: polar, k_alpha: 0.1}\n");
  const auto r = run_cli("compare " + path + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output.rfind(path + ":4: controller.k_alpha: ", 0), 0u) << r.output;
}

TEST(Compare, SweepRepeatsEveryRunForEachValueAndTabulatesThem) {
  const auto dir = fresh_dir("compare_sweep");
  const auto r = run_cli("compare " + kTable1 + " --out " + dir.string() +
                         " --quiet --no-plots --set duration_s=20 --sweep reference.period_s=50,200");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* run : {"polar@50", "polar@200", "lqr@50", "lqr@200"})
    EXPECT_TRUE(std::filesystem::exists(dir / run / "trajectory.csv")) << run;
  const std::string csv = read_text(dir / "sweep.csv");
  EXPECT_EQ(csv.rfind("name,reference.period_s,max_error_norm_m,", 0), 0u) << csv;
  EXPECT_NE(csv.find("\npolar,50,"), std::string::npos);
  EXPECT_NE(csv.find("\nlqr,200,"), std::string::npos);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
  // The polar law lags by about v_r / k_rho: four times the speed, several times the error.
  auto metric = [&](const std::string& prefix) {
    const auto at = csv.find("\n" + prefix);
    const auto start = csv.find(',', csv.find(',', at + 1) + 1) + 1;
    return std::stod(csv.substr(start, csv.find(',', start) - start));
  };
  EXPECT_GT(metric("polar,50,"), 2.0 * metric("polar,200,"));
}

// A swept string value may hold quotes: the run names carrying it stay valid JSON and CSV.
TEST(Compare, RunNamesWithQuotesAreEscapedInTheJsonAndQuotedInTheCsv) {
  const auto dir = fresh_dir("compare_quotes");
  const auto r = run_cli("compare " + kTable1 + " --out " + dir.string() +
                         " --quiet --no-plots --no-report --set duration_s=1 --sweep 'description=say \"hi\",plain'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string json = read_text(dir / "comparison.json");
  EXPECT_NE(json.find("{\"name\": \"polar@say \\\"hi\\\"\", \"dir\": \"polar@say \\\"hi\\\"\""), std::string::npos) << json;
  const auto parsed = testing::run_shell("python3 -c \"import json,sys; d=json.load(open(sys.argv[1])); "
                                         "print(','.join(r['name'] for r in d['runs']))\" " + (dir / "comparison.json").string());
  EXPECT_EQ(parsed.output, "polar@say \"hi\",lqr@say \"hi\",polar@plain,lqr@plain\n");
  const std::string csv = read_text(dir / "comparison.csv");
  EXPECT_NE(csv.find("\n\"polar@say \"\"hi\"\"\",0."), std::string::npos) << csv;
  const std::string sweep = read_text(dir / "sweep.csv");
  EXPECT_NE(sweep.find("\npolar,\"say \"\"hi\"\"\",0."), std::string::npos) << sweep;
}

TEST(Compare, RefusesAMalformedSweep) {
  const auto r = run_cli("compare " + kTable1 + " --sweep reference.period_s");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "--sweep reference.period_s: expected key.path=value1,value2,...\n");
}

// The value a run ran with, as its scenario.resolved.yaml says ("  k_rho: 0.1").
std::string resolved_line(const std::filesystem::path& run_dir, const std::string& key) {
  const std::string text = read_text(run_dir / "scenario.resolved.yaml");
  const auto at = text.find("\n  " + key + ": ");
  if (at == std::string::npos) return "";
  return text.substr(at + 1, text.find('\n', at + 1) - at - 1);
}

TEST(Compare, SweepOfOneRunsGainReachesThatRunAndOnlyIt) {
  // Before the fix the compare entry's controller section replaced the swept value: both runs
  // said k_rho 0.2 and were byte-identical, while sweep.csv claimed 0.1 and 0.4.
  const auto dir = fresh_dir("compare_sweep_gain");
  const auto r = run_cli("compare " + kTable1 + " --out " + dir.string() +
                         " --quiet --no-plots --set duration_s=20 --sweep polar.controller.k_rho=0.1,0.3");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(resolved_line(dir / "polar@0.1", "k_rho"), "  k_rho: 0.1");
  EXPECT_EQ(resolved_line(dir / "polar@0.3", "k_rho"), "  k_rho: 0.3");
  EXPECT_NE(read_text(dir / "polar@0.1" / "trajectory.csv"), read_text(dir / "polar@0.3" / "trajectory.csv"));
  // The LQR run is not reached by the sweep: it runs once, under its own name.
  EXPECT_TRUE(std::filesystem::exists(dir / "lqr" / "trajectory.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "lqr@0.1"));
  const std::string csv = read_text(dir / "sweep.csv");
  EXPECT_EQ(csv.rfind("name,polar.controller.k_rho,max_error_norm_m,", 0), 0u) << csv;
  EXPECT_NE(csv.find("\npolar,0.1,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\npolar,0.3,"), std::string::npos) << csv;
  EXPECT_EQ(csv.find("\nlqr"), std::string::npos) << csv;
  // The lag of the polar law is about v_r / k_rho (tests/sim/paper_table1_test.cpp): three times
  // the gain, a third of the lag (0.31 m against 0.10 m at v_r = 0.031 m/s), so less error.
  auto max_error = [&](const std::string& prefix) {
    const auto at = csv.find("\n" + prefix);
    const auto start = csv.find(',', csv.find(',', at + 1) + 1) + 1;
    return std::stod(csv.substr(start, csv.find(',', start) - start));
  };
  EXPECT_GT(max_error("polar,0.1,"), max_error("polar,0.3,"));
}

TEST(Compare, AGainGivenToEveryRunThatOneRunLacksIsAnErrorNamingTheRun) {
  const auto dir = fresh_dir("compare_gain_everyone");
  const auto r = run_cli("compare " + kTable1 + " --out " + (dir / "out").string() +
                         " --quiet --sweep controller.k_rho=0.1,0.4");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output.rfind("--set controller.k_rho=0.1: controller.k_rho: unknown key (known: ", 0), 0u) << r.output;
  EXPECT_NE(r.output.find("(in compare run 'lqr'; to set it on some runs only, address them by name: "
                          "--set polar.controller.k_rho=0.1)\n"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(Compare, SetOfAControllerKeyIsWhatEveryRunRunsWithAfterItsEntry) {
  const auto dir = fresh_dir("compare_set_after_entry");
  const std::string path = testing::write_text(dir / "two.yaml",
                                               "duration_s: 2\ncompare:\n"
                                               "  - {name: a, controller: {name: polar, k_rho: 0.2}}\n"
                                               "  - {name: b, controller: {name: polar, k_rho: 0.5}}\n");
  const auto r = run_cli("compare " + path + " --out " + (dir / "out").string() +
                         " --quiet --no-plots --set controller.k_rho=0.3 --set b.controller.k_alpha=0.9");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(resolved_line(dir / "out" / "a", "k_rho"), "  k_rho: 0.3");
  EXPECT_EQ(resolved_line(dir / "out" / "b", "k_rho"), "  k_rho: 0.3");
  EXPECT_EQ(resolved_line(dir / "out" / "a", "k_alpha"), "  k_alpha: 0.39");  // the default
  EXPECT_EQ(resolved_line(dir / "out" / "b", "k_alpha"), "  k_alpha: 0.9");
}

TEST(Compare, AnOverrideAddressedToNoRunIsAnError) {
  const auto dir = fresh_dir("compare_unknown_run");
  const auto r = run_cli("compare " + kTable1 + " --out " + (dir / "out").string() + " --set kanayama.controller.k_x=1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "--set kanayama.controller.k_x=1: kanayama: neither a scenario key nor a run of this "
                      "comparison (runs: polar, lqr)\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(Compare, ARunNamedLikeAScenarioKeyIsRefused) {
  const auto dir = fresh_dir("compare_run_named_key");
  const std::string path =
      testing::write_text(dir / "bad.yaml", "duration_s: 1\ncompare:\n  - {name: controller, controller: {name: polar}}\n");
  const auto r = run_cli("compare " + path + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, path + ":3: compare[0].name: 'controller' is a scenario key; give the run another name\n");
}

TEST(Run, RefusesAFileWithACompareListUnlessAnEntryIsNamed) {
  const auto dir = fresh_dir("run_compare_file");
  auto r = run_cli("run " + kTable1 + " --out " + (dir / "all").string() + " --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, kTable1 + ":19: compare: this file compares 2 runs (polar, lqr): run them with `trackbench "
                                "compare " + kTable1 + "`, or one of them with `--entry NAME`\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "all"));
  r = run_cli("run " + kTable1 + " --entry lqr --out " + (dir / "lqr").string() + " --quiet --set duration_s=1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(resolved_line(dir / "lqr", "name"), "  name: \"lqr_tracking\"");
  r = run_cli("run " + kTable1 + " --entry nope --out " + (dir / "nope").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, kTable1 + ":19: compare: --entry nope: no run of this name (runs: polar, lqr)\n");
}

TEST(Run, SettingASectionsSelectorSaysHowToReplaceTheWholeSection) {
  const std::string circle = trackbench::testing::source_dir() + "/scenarios/paper/circle_polar.yaml";
  const auto dir = fresh_dir("run_selector_override");
  auto r = run_cli("run " + circle + " --out " + (dir / "a").string() + " --set inner_loop.name=none");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "--set inner_loop.name=none: inner_loop.q: not a key of inner_loop 'none' (it has no other keys); "
                      "it is the file's (" + circle + ":30): to replace the whole section, --set 'inner_loop={name: none}'\n");
  r = run_cli("run " + circle + " --out " + (dir / "b").string() + " --quiet --set duration_s=1 --set 'inner_loop={name: none}'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(read_text(dir / "b" / "scenario.resolved.yaml").find("inner_loop:\n  name: \"none\"\n"), std::string::npos);
}

TEST(LqrCommand, PrintsTheServoGainBesideThePapersK) {
  const auto r = run_cli("lqr --model models/motor_paper.yaml --servo --q 0.98 --r 30.2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("K_x (on the motor state) = [-0.782091 0.00998683]"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("paper: [-0.7824 0.01]"), std::string::npos);
}

TEST(LqrCommand, RefusesAnAbsurdReferenceSpeedInsteadOfPrintingAZeroGain) {
  // Before: --v-r 1e308 printed K = 0 and poles 0 with exit 0.
  const auto r = run_cli("lqr --tracking --v-r 1e308");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "trackbench: --v-r: expected a finite number in [-100, 100], got '1e308' (see trackbench lqr --help)\n");
  EXPECT_EQ(r.output.find("K ="), std::string::npos);
}

TEST(LqrCommand, RefusesANotANumberWeightThatCli11sOwnCheckLetThrough) {
  // NaN fails every comparison, so CLI::PositiveNumber accepted --q nan.
  const auto r = run_cli("lqr --servo --q nan");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "trackbench: --q: expected a finite number in (0, 1e+12], got 'nan' (see trackbench lqr --help)\n");
}

TEST(LqrCommand, RefusesAMissingModelFile) {
  const auto r = run_cli("lqr --model /nonexistent/motor.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "/nonexistent/motor.yaml: no such file\n");
}

}  // namespace
}  // namespace trackbench
