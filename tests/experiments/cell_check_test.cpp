// A resumed or merged experiment holds only cells it can prove are its own and whole: a damaged
// cell file is run again (one line says which and why) or, by merge, refused. Through the CLI.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "cli_helpers.h"

namespace trackbench {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::read_text;
using testing::run_cli;
using testing::write_text;

// Two entries, 12 trials: 12 cells, trials.csv of 1 + 24 lines.
const char* kSmall =
    "duration_s: 0.2\n"
    "compare:\n"
    "  - {name: polar, controller: {name: polar}}\n"
    "  - {name: kanayama, controller: {name: kanayama}}\n"
    "experiment:\n"
    "  trials: 12\n"
    "  seed: 3\n"
    "  draws:\n"
    "    initial_pose.y: {dist: normal, mean: 0, std: 0.05}\n";


// Each way a cell file can be not what it claims: the damage, and the reason the rerun names.
struct Damage {
  std::string name, why;
  std::string (*make)(const std::string& cell, const std::string& foreign, const std::string& neighbour);
};
const std::vector<Damage> kDamages = {
    {"truncated", "no trailer line",
     [](const std::string& c, const std::string&, const std::string&) { return c.substr(0, 100); }},
    {"garbage", "no trailer line",
     [](const std::string&, const std::string&, const std::string&) {
       static const char bytes[] = "\x89PNG\r\n\x1a\n,,\"unterminated\n\0\xff 1,2,3\n";  // a NUL, a lone quote
       return std::string(bytes, sizeof bytes - 1) + std::string(40, 'x');
     }},
    {"foreign", "written by another experiment",
     [](const std::string&, const std::string& f, const std::string&) { return f; }},
    {"widened", "its rows were changed",
     [](const std::string& c, const std::string&, const std::string&) {
       // Two more fields on every row, the trailer left as it was.
       std::istringstream in(c);
       std::string out, line;
       while (std::getline(in, line)) out += line + (line.rfind("# ", 0) == 0 ? "" : ",9,9") + "\n";
       return out;
     }},
    {"moved", "holds cell 4, not cell 5",
     [](const std::string&, const std::string&, const std::string& n) { return n; }},
};

TEST(ExperimentResume, ACellThatFailsItsCheckIsRunAgainAndTrialsCsvEqualsTheUninterruptedRun) {
  const auto dir = fresh_dir("experiment_resume_damaged");
  const std::string path = write_text(dir / "e.yaml", kSmall);
  ASSERT_EQ(run_cli("experiment " + path + " -q --no-stats --out " + (dir / "full").string()).exit_code, 0);
  const std::string trials = read_text(dir / "full" / "trials.csv");
  ASSERT_EQ(trackbench::testing::count_lines(trials), 1u + 24u);
  // Another experiment (longer runs) with the same cells: its cell 5 looks like ours.
  const std::string other = write_text(dir / "other.yaml", std::string(kSmall).replace(12, 3, "0.3"));
  ASSERT_EQ(run_cli("experiment " + other + " -q --no-stats --out " + (dir / "other").string()).exit_code, 0);
  const std::string cell5 = read_text(dir / "full" / "cells" / "c00000005.csv");
  const std::string foreign = read_text(dir / "other" / "cells" / "c00000005.csv");
  const std::string cell4 = read_text(dir / "full" / "cells" / "c00000004.csv");
  ASSERT_NE(foreign, cell5);

  for (const auto& d : kDamages) {
    const fs::path out = dir / ("resumed_" + d.name);
    fs::copy(dir / "full", out, fs::copy_options::recursive);
    fs::remove(out / "trials.csv");
    const fs::path cell = out / "cells" / "c00000005.csv";
    write_text(cell, d.make(cell5, foreign, cell4));
    // The statistics run too on the garbage cell: they read trials.csv, which must be whole.
    const bool stats = d.name == "garbage";
    const auto r = run_cli("experiment " + path + (stats ? " -q" : " --no-stats") + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 0) << d.name << "\n" << r.output;
    EXPECT_EQ(read_text(out / "trials.csv"), trials) << d.name;
    // One line for the cell, saying which and why, then the cell is run again.
    const std::string said = "trackbench experiment: " + cell.string() + ": ";
    const auto at = r.output.find(said);
    if (at == std::string::npos) {
      ADD_FAILURE() << d.name << ": no line names the cell\n" << r.output;
      continue;
    }
    const std::string line = r.output.substr(at, r.output.find('\n', at) - at);
    EXPECT_NE(line.find(d.why), std::string::npos) << line;
    EXPECT_EQ(line.substr(line.size() - 24), "; running the cell again") << line;
    EXPECT_EQ(r.output.find(said, at + 1), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("Traceback"), std::string::npos) << r.output;
    if (!stats) {
      EXPECT_NE(r.output.find("(1 run now, 11 already there)"), std::string::npos) << r.output;
    }
    EXPECT_EQ(read_text(cell), cell5) << d.name;
  }
}

TEST(ExperimentResume, AShardSharingAFolderLeavesTrialsCsvUnwrittenWhileAnotherShardsCellFailsItsCheck) {
  // Both shards into one folder: the last to finish writes trials.csv from every cell there.
  const auto dir = fresh_dir("experiment_shared_folder");
  const std::string path = write_text(dir / "e.yaml", kSmall);
  const std::string out = (dir / "out").string();
  for (const char* s : {"0", "1"})
    ASSERT_EQ(run_cli("experiment " + path + " -q --no-stats --shard " + s + "/2 --out " + out).exit_code, 0);
  const std::string trials = read_text(dir / "out" / "trials.csv");
  ASSERT_EQ(trackbench::testing::count_lines(trials), 1u + 24u);
  fs::remove(dir / "out" / "trials.csv");
  const fs::path cell = dir / "out" / "cells" / "c00000005.csv";  // shard 1's
  write_text(cell, read_text(cell).substr(0, 100));
  auto r = run_cli("experiment " + path + " -q --no-stats --shard 0/2 --out " + out);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "trackbench experiment: " + cell.string() +
                          ": no trailer line (cut short, or not written as a cell of this version); another shard's "
                          "cell: trials.csv is not written until that shard runs again\n");
  EXPECT_FALSE(fs::exists(dir / "out" / "trials.csv"));
  r = run_cli("experiment " + path + " -q --no-stats --shard 1/2 --out " + out);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_text(dir / "out" / "trials.csv"), trials);
}

TEST(ExperimentResume, MergeRefusesACellThatFailsItsCheckWithOneLineNamingTheFile) {
  const auto dir = fresh_dir("experiment_merge_damaged");
  const std::string path = write_text(dir / "e.yaml", kSmall);
  const std::string other = write_text(dir / "other.yaml", std::string(kSmall).replace(12, 3, "0.3"));
  ASSERT_EQ(run_cli("experiment " + other + " -q --no-stats --out " + (dir / "other").string()).exit_code, 0);
  for (const char* s : {"0", "1"})
    ASSERT_EQ(run_cli("experiment " + path + " -q --no-stats --shard " + s + "/2 --out " +
                      (dir / ("s" + std::string(s))).string())
                  .exit_code,
              0);
  const std::string cell5 = read_text(dir / "s1" / "cells" / "c00000005.csv");
  const std::string cell3 = read_text(dir / "s1" / "cells" / "c00000003.csv");
  const std::string foreign = read_text(dir / "other" / "cells" / "c00000005.csv");
  for (const auto& d : kDamages) {
    const fs::path cell = dir / "s1" / "cells" / "c00000005.csv";
    // The other cell's case: cell 3 (the same shard's) under cell 5's name.
    write_text(cell, d.make(cell5, foreign, cell3));
    const fs::path out = dir / ("merged_" + d.name);
    const auto r =
        run_cli("merge " + (dir / "s0").string() + " " + (dir / "s1").string() + " --no-stats --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << d.name << "\n" << r.output;
    const std::string why = d.name == "moved" ? "holds cell 3, not cell 5" : d.why;
    EXPECT_EQ(r.output.rfind("merge: " + cell.string() + ": ", 0), 0u) << r.output;
    EXPECT_NE(r.output.find(why), std::string::npos) << r.output;
    EXPECT_EQ(trackbench::testing::count_lines(r.output), 1u) << r.output;
    EXPECT_FALSE(fs::exists(out)) << d.name << ": a refused merge leaves no folder behind";
  }
  // Put back, the shards merge into the one-machine result.
  write_text(dir / "s1" / "cells" / "c00000005.csv", cell5);
  ASSERT_EQ(run_cli("experiment " + path + " -q --no-stats --out " + (dir / "one").string()).exit_code, 0);
  const auto r = run_cli("merge " + (dir / "s0").string() + " " + (dir / "s1").string() + " --no-stats --out " +
                         (dir / "merged").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_text(dir / "merged" / "trials.csv"), read_text(dir / "one" / "trials.csv"));
}

}  // namespace
}  // namespace trackbench
