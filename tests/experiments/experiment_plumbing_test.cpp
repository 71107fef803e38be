// The experiment command's plumbing (issue 19, item 4): one process per output folder, the exit
// code of a signal, names too long for the file system, and --shard read strictly.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_helpers.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::fresh_dir;
using testing::read_text;
using testing::run_cli;
using testing::write_text;

const std::string kExe = trackbench::testing::built(TRACKBENCH_EXE);

// Two entries on a short circle; `trials` Monte Carlo trials.
std::string small_experiment(int trials) {
  return "duration_s: 2\n"
         "initial_pose: {x: 1.0, y: 0.0, theta: 0.0}\n"
         "reference: {type: circle, radius_m: 1.0, center: [0, 0], period_s: 50, direction: ccw}\n"
         "inner_loop: {name: lqr_servo, q: 0.98, r: 30.2}\n"
         "compare:\n"
         "  - {name: polar, controller: {name: polar}}\n"
         "  - {name: kanayama, controller: {name: kanayama}}\n"
         "experiment:\n"
         "  trials: " +
         std::to_string(trials) +
         "\n"
         "  seed: 5\n"
         "  draws:\n"
         "    initial_pose.y: {dist: normal, mean: 0, std: 0.05}\n";
}

TEST(ExperimentPlumbing, ASecondProcessOnTheSameFolderIsRefusedNamingTheHoldersPidAndHost) {
  // Before: both ran the same cells, and now and then one exited 1 ("cannot rename: No such file
  // or directory [.experiment.json.tmp]"). The holder here is flock(1) keeping the lock file that
  // a first experiment wrote its name into.
  const auto dir = fresh_dir("plumbing_lock");
  const std::string path = write_text(dir / "e.yaml", small_experiment(2));
  fs::create_directories(dir / "out");
  write_text(dir / "out" / ".experiment.lock", "pid 4242 on testhost\n");
  const CliResult r = testing::run_shell("flock -n '" + (dir / "out" / ".experiment.lock").string() + "' " + kExe +
                                         " experiment " + path + " -q --no-stats --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, "--out " + (dir / "out").string() +
                          ": another trackbench experiment (pid 4242 on testhost) is writing this folder; wait for it "
                          "to end (the same command then resumes) or choose another folder\n");
  EXPECT_FALSE(fs::exists(dir / "out" / "experiment.json"));
  EXPECT_FALSE(fs::exists(dir / "out" / "cells"));
  // Once the holder is gone the folder is free, and the lock file names the new holder meanwhile.
  const CliResult again = run_cli("experiment " + path + " -q --no-stats --out " + (dir / "out").string());
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_TRUE(fs::exists(dir / "out" / "trials.csv"));
  EXPECT_EQ(read_text(dir / "out" / ".experiment.lock").rfind("pid ", 0), 0u);
}

TEST(ExperimentPlumbing, TwoProcessesStartedTogetherOnOneFolderNeverFailWithAnInternalError) {
  const auto dir = fresh_dir("plumbing_race");
  const std::string path = write_text(dir / "e.yaml", small_experiment(4));
  ASSERT_EQ(run_cli("experiment " + path + " -q --no-stats -j 1 --out " + (dir / "alone").string()).exit_code, 0);
  for (int pair = 0; pair < 3; ++pair) {
    const fs::path out = dir / ("out" + std::to_string(pair));
    const std::string one = kExe + " experiment " + path + " -q --no-stats -j 1 --out " + out.string();
    // Each process's exit code on a line of its own: 0 (it ran) or 2 (refused), never 1.
    const CliResult r = testing::run_shell("(" + one + " >/dev/null 2>&1; echo rc=$?) & (" + one +
                                           " >/dev/null 2>&1; echo rc=$?) & wait");
    EXPECT_EQ(r.output.find("rc=1"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("rc=0"), std::string::npos) << r.output;
    // The one refused leaves the folder to the other; a rerun completes what is missing.
    ASSERT_EQ(run_cli("experiment " + path + " -q --no-stats --out " + out.string()).exit_code, 0);
    EXPECT_EQ(read_text(out / "trials.csv"), read_text(dir / "alone" / "trials.csv"));
  }
}

// The experiment in the background, `signal` sent once its first cell is written; its exit code
// and what it said.
CliResult interrupted_by(const std::string& name, const std::string& signal) {
  const auto dir = fresh_dir(name);
  const std::string path = write_text(dir / "e.yaml", small_experiment(400));
  const std::string out = (dir / "out").string();
  return testing::run_shell(kExe + " experiment " + path + " -q --no-stats -j 1 --out " + out + " 2>&1 & p=$!; " +
                            "for i in $(seq 600); do [ -e " + out +
                            "/cells/c00000000.csv ] && break; sleep 0.1; done; " + "kill -" + signal +
                            " $p; wait $p; echo rc=$?");
}

TEST(ExperimentPlumbing, SigtermAndSighupExit128PlusTheSignalAsRunDoes) {
  // Before: 130 for both, where the README's table says 143 and 129.
  CliResult r = interrupted_by("plumbing_sigterm", "TERM");
  EXPECT_NE(r.output.find("trackbench experiment: interrupted (SIGTERM); "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("rc=143\n"), std::string::npos) << r.output;
  r = interrupted_by("plumbing_sighup", "HUP");
  EXPECT_NE(r.output.find("trackbench experiment: interrupted (SIGHUP); "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("rc=129\n"), std::string::npos) << r.output;
  r = interrupted_by("plumbing_sigint", "INT");
  EXPECT_NE(r.output.find("rc=130\n"), std::string::npos) << r.output;
}

TEST(ExperimentPlumbing, ARunNameLongerThanAFileNameIsRefusedAtLoadBeforeAnyRunIsWritten) {
  // Before: the first run was written, then the second failed with "File name too long".
  const auto dir = fresh_dir("plumbing_long_name");
  const std::string name(300, 'n');
  const std::string path =
      write_text(dir / "c.yaml", "duration_s: 0.05\ncompare:\n  - {name: first}\n  - {name: " + name + "}\n");
  CliResult r = run_cli("compare " + path + " -q --no-plots --no-report --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, path +
                          ":4: compare[1].name: 'nnnnnnnnnnnnnnnnnnnnnnnn...' is 300 bytes; a folder name holds at "
                          "most 255\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
  // 255 is a name.
  write_text(dir / "c.yaml",
             "duration_s: 0.05\ncompare:\n  - {name: first}\n  - {name: " + std::string(255, 'n') + "}\n");
  r = run_cli("compare " + path + " -q --no-plots --no-report --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST(ExperimentPlumbing, ARunWhosePathWouldPassPathMaxIsRefusedBeforeAnyRunIsWritten) {
  // --out about 3,900 bytes deep: the run 'a' fits, the run named with 250 bytes does not (its
  // files' paths pass PATH_MAX, 4096). Before: 'a' was written, then the other failed.
  const auto dir = fresh_dir("plumbing_path_max");
  fs::path out = dir;
  while (out.string().size() + 201 <= 3900) out /= std::string(200, 'p');
  out /= std::string(3900 - out.string().size() - 1, 'q');
  const std::string long_name(250, 'b');
  const std::string path =
      write_text(dir / "c.yaml", "duration_s: 0.05\ncompare:\n  - {name: a}\n  - {name: " + long_name + "}\n");
  const CliResult r = run_cli("compare " + path + " -q --no-plots --no-report --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output.rfind("run '" + long_name.substr(0, 40) + "': output folder " + (out / long_name).string() +
                               ": the paths of its files would be ",
                           0),
            0u)
      << r.output;
  EXPECT_NE(r.output.find(" bytes, beyond PATH_MAX (4096)\n"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << r.output;
  EXPECT_FALSE(fs::exists(dir / std::string(200, 'p')));
  // `run --out` too.
  const CliResult one = run_cli("run " + path + " --entry a -q --out " + (out / long_name).string());
  EXPECT_EQ(one.exit_code, 2) << one.output;
  EXPECT_EQ(one.output.rfind("output folder " + (out / long_name).string() + ": the paths of its files would be ", 0),
            0u);
  EXPECT_FALSE(fs::exists(dir / std::string(200, 'p')));
}

TEST(ExperimentPlumbing, ShardIsReadStrictlyWithOneLineAndExit2) {
  // Before: 01/4, " 1/4" and +1/2 were taken as shard 1.
  const auto dir = fresh_dir("plumbing_shard");
  const std::string path = write_text(dir / "e.yaml", small_experiment(2));
  const std::string out = (dir / "out").string();
  for (const std::string bad : {"01/4", " 1/4", "+1/2", "1/4 ", "1/04", "-0/2", "1", "a/b", "1/2/3"}) {
    const CliResult r = run_cli("experiment " + path + " -q --out " + out + " --shard '" + bad + "'");
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output;
    EXPECT_EQ(r.output, "--shard '" + bad + "': expected I/N in plain decimal digits, e.g. --shard 0/4\n") << bad;
  }
  for (const std::string bad : {"3/2", "2/2", "0/0"}) {
    const CliResult r = run_cli("experiment " + path + " -q --out " + out + " --shard " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output;
    EXPECT_EQ(r.output.rfind("--shard '" + bad + "': expected I/N with 0 <= I < N, got I = ", 0), 0u) << r.output;
  }
  EXPECT_FALSE(fs::exists(out));
  const CliResult ok = run_cli("experiment " + path + " -q --no-stats --out " + out + " --shard 1/2");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
}

TEST(ExperimentPlumbing, TrialsCsvWritesWholeNumbersAsIntegers) {
  // 100,000 control ticks were 1e+05 in trials.csv.
  const auto dir = fresh_dir("plumbing_integers");
  const std::string path = write_text(dir / "e.yaml",
                                      "duration_s: 100\ncontrol: {period_s: 0.001}\nplant: {model: kinematic}\n"
                                      "compare:\n  - {name: a}\n  - {name: b}\nexperiment: {trials: 2, seed: 1}\n");
  const CliResult r = run_cli("experiment " + path + " -q --no-stats --out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string trials = read_text(dir / "out" / "trials.csv");
  EXPECT_EQ(trials.find("e+05"), std::string::npos) << trials;
  EXPECT_NE(trials.find(",100000"), std::string::npos) << trials;
}

}  // namespace
}  // namespace trackbench
