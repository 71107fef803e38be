// Where the build tree's binaries find their files (sim/install_paths.h): the source tree through
// the marker at the build root, TRACKBENCH_DATA_DIR over it, and a missing data folder or script
// as an install fault (exit code 1) naming what was looked for. The installed copy: tests/install.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "cli_helpers.h"
#include "core/error.h"
#include "sim/install_paths.h"
#include "tests/support/test_paths.h"

namespace fs = std::filesystem;

namespace trackbench {
namespace {

using testing::fresh_dir;
using testing::read_text;
using testing::run_cli;

// Sets an environment variable for one test, and puts back what was there.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_.empty()) unsetenv(name_);
    else setenv(name_, old_.c_str(), 1);
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::string old_;
};

TEST(InstallPaths, TheBuildTreeFindsItsSourceTreeThroughTheMarker) {
  unsetenv("TRACKBENCH_DATA_DIR");
  const auto tree = find_build_tree();
  ASSERT_TRUE(tree.has_value());
  EXPECT_EQ(fs::path(tree->marker), fs::path(trackbench::testing::binary_dir()) / "trackbench-build-tree.txt");
  EXPECT_TRUE(fs::equivalent(tree->source_dir, trackbench::testing::source_dir()));
  EXPECT_TRUE(fs::equivalent(data_dir(), trackbench::testing::source_dir()));
  EXPECT_TRUE(fs::equivalent(installed_file("scripts/report.py"), fs::path(trackbench::testing::source_dir()) / "scripts/report.py"));
}

TEST(InstallPaths, TheVariableNamesTheDataFolder) {
  const auto dir = fresh_dir("install_paths_env");
  ScopedEnv env("TRACKBENCH_DATA_DIR", dir.string());
  EXPECT_EQ(data_dir(), dir.string());
  // A file it lacks is not looked for elsewhere: the message names where it was looked for.
  try {
    installed_file("scripts/report.py");
    FAIL() << "no InstallError";
  } catch (const InstallError& e) {
    EXPECT_NE(std::string(e.what()).find("scripts/report.py: looked for " + (dir / "scripts/report.py").string()),
              std::string::npos)
        << e.what();
  }
}

TEST(InstallPaths, ANamedDataFolderThatIsNotThereIsAnInstallFault) {
  ScopedEnv env("TRACKBENCH_DATA_DIR", "/nonexistent/trackbench-data");
  EXPECT_FALSE(find_data_dir().has_value());
  try {
    data_dir();
    FAIL() << "no InstallError";
  } catch (const InstallError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/trackbench-data (TRACKBENCH_DATA_DIR)"), std::string::npos)
        << e.what();
  }
}

TEST(InstallPaths, ShippedNamesAreFoundFromAnyFolderAndTheOverrideIsUsed) {
  const auto dir = fresh_dir("install_paths_cli");
  // A copy of the data folder that the variable names: the run's resolved scenario shows it.
  const auto copy = dir / "data";
  fs::create_directories(copy / "scenarios");
  fs::copy(fs::path(trackbench::testing::source_dir()) / "models", copy / "models", fs::copy_options::recursive);
  fs::copy_file(fs::path(trackbench::testing::source_dir()) / "scenarios/default.yaml", copy / "scenarios/default.yaml");
  const auto r = run_cli("run scenarios/default.yaml --quiet --set duration_s=0.1 --out " + (dir / "out").string(),
                         "cd " + dir.string() + " && TRACKBENCH_DATA_DIR=" + copy.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(read_text(dir / "out/scenario.resolved.yaml").find("urdf: \"" + (copy / "models/diffbot.urdf").string() + "\""),
            std::string::npos);
}

TEST(InstallPaths, AMissingScriptIsExitCode1NamingTheFile) {
  const auto dir = fresh_dir("install_paths_missing_script");
  fs::create_directories(dir / "data/models");
  fs::create_directories(dir / "cmp");
  const auto r = run_cli("report " + (dir / "cmp").string(), "TRACKBENCH_DATA_DIR=" + (dir / "data").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("missing installed file scripts/report"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find((dir / "data/scripts/report").string()), std::string::npos) << r.output;
}

}  // namespace
}  // namespace trackbench
