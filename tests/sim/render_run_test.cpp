// Frames of a real run: their number, and that rendering never changes the simulation.
#include <gtest/gtest.h>

#include <algorithm>
#include <iterator>

#include "cli_helpers.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

using testing::fresh_dir;
using testing::read_text;
using testing::run_cli;

const std::string kCircle = trackbench::testing::source_dir() + "/scenarios/paper/circle_polar.yaml";

std::size_t count_frames(const std::filesystem::path& dir) {
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "frames"))
    if (e.path().extension() == ".png") ++n;
  return n;
}

TEST(RenderRun, WritesDurationOverEveryFramesPlusTheFirstAndATrajectoryImage) {
  // 3 s at one frame every 0.25 s: frames at t = 0, 0.25, ..., 3.0 -> 3 / 0.25 + 1 = 13.
  const auto dir = fresh_dir("render_count");
  const auto r = run_cli("run " + kCircle + " --out " + dir.string() +
                         " --quiet --frames --set duration_s=3 --set render.every_s=0.25 --set render.width=160 "
                         "--set render.height=120");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(count_frames(dir), 13u);
  EXPECT_TRUE(std::filesystem::exists(dir / "frames" / "frame_000012.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "trajectory.png"));
  EXPECT_NE(read_text(dir / "metrics.json").find("\"frames_written\": 13"), std::string::npos);
}

TEST(RenderRun, FramesOnOrOffGiveByteIdenticalTrajectoryCsv) {
  const auto with = fresh_dir("render_with"), without = fresh_dir("render_without");
  const std::string common = " --quiet --set duration_s=4";
  ASSERT_EQ(run_cli("run " + kCircle + " --out " + with.string() + common +
                    " --frames --set render.every_s=0.1 --set render.camera=chase")
                .exit_code,
            0);
  ASSERT_EQ(run_cli("run " + kCircle + " --out " + without.string() + common).exit_code, 0);
  EXPECT_GE(count_frames(with), 41u);
  EXPECT_FALSE(std::filesystem::exists(without / "frames"));
  EXPECT_EQ(read_text(with / "trajectory.csv"), read_text(without / "trajectory.csv"));
}

TEST(RenderRun, RejectsABadRenderBlockAtLoadNamingFileLineAndKey) {
  const auto dir = fresh_dir("render_bad");
  const std::string zero = testing::write_text(dir / "zero.yaml", "duration_s: 1\nrender:\n  enabled: true\n  width: 0\n");
  auto r = run_cli("run " + zero + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output.rfind(zero + ":4: render.width: expected a integer", 0), 0u) << r.output;
  const std::string cam = testing::write_text(dir / "cam.yaml", "duration_s: 1\nrender:\n  camera: sideways\n");
  r = run_cli("run " + cam + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output.rfind(cam + ":3: render.camera: expected a string (one of: top, chase, fixed), got 'sideways'", 0), 0u)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(RenderRun, TwoRunsOfAScenarioWriteFramesThatAreTheSameFiles) {
  // Two encoder threads finish frames out of order; the files must not care. 3 s at 0.1 s:
  // 31 frames of 640 x 480, each compared byte for byte, and trajectory.png.
  const auto a = fresh_dir("render_same_a"), b = fresh_dir("render_same_b");
  const std::string common = " --quiet --frames --set duration_s=3 --set render.encode_threads=2";
  ASSERT_EQ(run_cli("run " + kCircle + " --out " + a.string() + common).exit_code, 0);
  ASSERT_EQ(run_cli("run " + kCircle + " --out " + b.string() + common).exit_code, 0);
  ASSERT_EQ(count_frames(a), 31u);
  ASSERT_EQ(count_frames(b), 31u);
  for (const auto& e : std::filesystem::directory_iterator(a / "frames"))
    EXPECT_EQ(read_text(e.path()), read_text(b / "frames" / e.path().filename())) << e.path().filename();
  EXPECT_EQ(read_text(a / "trajectory.png"), read_text(b / "trajectory.png"));
}

TEST(RenderRun, AFramesFolderThatCannotBeMadeIsOneLineExitCode2AndNothingWritten) {
  // A file where the frames folder should go.
  const auto dir = fresh_dir("render_frames_is_a_file");
  testing::write_text(dir / "frames", "the user's file\n");
  const auto r = run_cli("run " + kCircle + " --out " + dir.string() + " --quiet --frames --set duration_s=1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, (dir / "frames").string() + ": cannot create the folder: Not a directory\n");
  EXPECT_EQ(read_text(dir / "frames"), "the user's file\n");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()), 1);
}

TEST(RenderRun, AFramesFolderThatTakesNoFilesIsOneLineExitCode2AndNothingWritten) {
  // A folder that exists but where no file can be made (root writes anywhere else, so procfs).
  const auto dir = fresh_dir("render_frames_unwritable");
  std::filesystem::create_directory_symlink("/proc/self", dir / "frames");
  const auto r = run_cli("run " + kCircle + " --out " + dir.string() + " --quiet --frames --set duration_s=1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output.rfind((dir / "frames").string() + ": cannot write into the folder: ", 0), 0u) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "trajectory.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "metrics.json"));
}

TEST(RenderRun, ADiskThatFillsUpMidRunIsOneLineANonZeroExitAndTheFramesBeforeAreWhole) {
  // Frame 3's temporary file is /dev/full: it opens, and its bytes are refused (ENOSPC).
  const auto dir = fresh_dir("render_disk_full");
  std::filesystem::create_directories(dir / "frames");
  std::filesystem::create_symlink("/dev/full", dir / "frames" / "frame_000003.png.tmp");
  const auto r = run_cli("run " + kCircle + " --out " + dir.string() +
                         " --quiet --frames --set duration_s=2 --set render.width=160 --set render.height=120");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "trackbench: error: render: cannot write " + (dir / "frames" / "frame_000003.png").string() +
                          ": No space left on device\n");
  // Frames 0-2 are complete files, nothing after the gap, and no log that claims a whole run.
  EXPECT_EQ(count_frames(dir), 3u);
  EXPECT_TRUE(std::filesystem::exists(dir / "frames" / "frame_000002.png"));
  EXPECT_FALSE(std::filesystem::exists(dir / "trajectory.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "metrics.json"));
}

}  // namespace
}  // namespace trackbench
