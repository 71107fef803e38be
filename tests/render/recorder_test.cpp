#include "render/recorder.h"

#include <gtest/gtest.h>

#include <cstdlib>

#include "tests/render/png_decode.h"
#include "tests/render/test_scene.h"
#include "tests/support/test_paths.h"

namespace trackbench::render {
namespace {

RenderSettings small_settings() {
  RenderSettings s;
  s.enabled = true;
  s.every_s = 0.1;
  s.width = 96;
  s.height = 64;
  s.trajectory_width = 160;
  s.trajectory_height = 120;
  return s;
}

// Drives a 1 s "simulation" at dt = 10 ms the way the loop will: t accumulated as a sum of
// dt (so 0.1 is never hit exactly), a frame whenever one is due.
RecorderSummary run(RunRecorder& rec, double duration_s, double dt_s) {
  const auto ref = testing::circle(100);
  SceneFrame f;
  double t = 0.0;
  const int steps = static_cast<int>(std::lround(duration_s / dt_s));
  for (int k = 0; k <= steps; ++k) {
    f = testing::circle_frame(t / duration_s, {});
    f.t_s = t;
    if (rec.frame_due(t)) rec.add_frame(f);
    t += dt_s;
  }
  return rec.finish(f);
}

std::vector<std::string> listing(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(RunRecorder, WritesOneFramePerIntervalPlusTheFirst) {
  // 1 s at every_s = 0.1 s: frames at t = 0, 0.1, ..., 1.0, so 1 / 0.1 + 1 = 11.
  const auto dir = trackbench::testing::scratch_dir("tests/render", "eleven");
  RunRecorder rec(small_settings(), testing::demo_robot(), testing::circle(100), dir);
  const RecorderSummary s = run(rec, 1.0, 0.01);
  EXPECT_EQ(s.frames, 11u);
  const auto names = listing(dir / "frames");
  ASSERT_EQ(names.size(), 11u);  // no .tmp left behind
  for (std::size_t i = 0; i < names.size(); ++i) {
    char expected[32];
    std::snprintf(expected, sizeof expected, "frame_%06zu.png", i);
    EXPECT_EQ(names[i], expected);
    const Image img = testing::read_png(dir / "frames" / names[i]);  // complete and decodable
    EXPECT_EQ(img.width, 96);
    EXPECT_EQ(img.height, 64);
  }
  const Image traj = testing::read_png(s.trajectory_png);
  EXPECT_EQ(traj.width, 160);
  EXPECT_EQ(traj.height, 120);
  EXPECT_FALSE(std::filesystem::exists(dir / "trajectory.png.tmp"));
}

TEST(RunRecorder, FrameCountFollowsEveryS) {
  // 2 s at 0.25 s with dt = 1/240 s: 2 / 0.25 + 1 = 9 frames.
  auto s = small_settings();
  s.every_s = 0.25;
  s.encode_threads = 2;
  const auto dir = trackbench::testing::scratch_dir("tests/render", "nine");
  RunRecorder rec(s, testing::demo_robot(), {}, dir);
  EXPECT_EQ(run(rec, 2.0, 1.0 / 240.0).frames, 9u);
  EXPECT_EQ(listing(dir / "frames").size(), 9u);
}

TEST(RunRecorder, WritesNoFramesWhenDisabledButStillTheTrajectory) {
  auto s = small_settings();
  s.enabled = false;
  const auto dir = trackbench::testing::scratch_dir("tests/render", "disabled");
  RunRecorder rec(s, testing::demo_robot(), testing::circle(100), dir);
  const RecorderSummary sum = run(rec, 1.0, 0.01);
  EXPECT_EQ(sum.frames, 0u);
  EXPECT_FALSE(std::filesystem::exists(dir / "frames"));
  EXPECT_TRUE(std::filesystem::exists(dir / "trajectory.png"));
}

TEST(RunRecorder, ReportsMissingFfmpegInOneLineInsteadOfFailing) {
  auto s = small_settings();
  s.video = true;
  const auto dir = trackbench::testing::scratch_dir("tests/render", "no_ffmpeg");
  const std::string old_path = std::getenv("PATH") ? std::getenv("PATH") : "";
  setenv("PATH", dir.c_str(), 1);  // a directory without ffmpeg
  RecorderSummary sum;
  {
    RunRecorder rec(s, testing::demo_robot(), testing::circle(100), dir);
    sum = run(rec, 0.3, 0.01);
  }
  setenv("PATH", old_path.c_str(), 1);
  EXPECT_FALSE(sum.video.has_value());
  EXPECT_NE(sum.video_message.find("ffmpeg not found"), std::string::npos) << sum.video_message;
  EXPECT_EQ(sum.video_message.find('\n'), std::string::npos);
  EXPECT_EQ(sum.frames, 4u);
}

TEST(RunRecorder, WritesAVideoWhenFfmpegIsInstalled) {
  if (find_on_path("ffmpeg").empty()) GTEST_SKIP() << "ffmpeg is not on PATH (apt-get install ffmpeg)";
  auto s = small_settings();
  s.video = true;
  s.width = 95;  // odd: the recorder pads to even for yuv420p
  const auto dir = trackbench::testing::scratch_dir("tests/render", "video");
  RunRecorder rec(s, testing::demo_robot(), testing::circle(100), dir);
  const RecorderSummary sum = run(rec, 1.0, 0.01);
  ASSERT_TRUE(sum.video.has_value()) << sum.video_message;
  EXPECT_GT(std::filesystem::file_size(*sum.video), 1000u);
}

TEST(RunRecorder, ReportsAnUnwritableFolder) {
  auto s = small_settings();
  const auto dir = trackbench::testing::scratch_dir("tests/render", "unwritable");
  RunRecorder rec(s, testing::demo_robot(), {}, dir);
  std::filesystem::remove_all(dir / "frames");  // frames/ vanishes under the recorder
  SceneFrame f = testing::circle_frame(0.0, testing::circle(10));
  rec.add_frame(f);
  EXPECT_THROW(rec.finish(f), std::runtime_error);
}

}  // namespace
}  // namespace trackbench::render

namespace trackbench::render {
namespace {

TEST(RunRecorder, RejectsAnUnknownPngFilterBeforeRendering) {
  auto s = small_settings();
  s.png_filter = "fast";
  EXPECT_THROW(RunRecorder(s, testing::demo_robot(), {}, trackbench::testing::scratch_dir("tests/render", "bad_filter")), std::invalid_argument);
}

TEST(RunRecorder, StopsCleanlyWithoutFinish) {
  // An exception in the simulation loop destroys the recorder mid-run: no hang, no crash,
  // and every file that exists is complete.
  const auto dir = trackbench::testing::scratch_dir("tests/render", "abandoned");
  {
    RunRecorder rec(small_settings(), testing::demo_robot(), testing::circle(50), dir);
    for (int i = 0; i < 20; ++i) rec.add_frame(testing::circle_frame(i / 20.0, {}));
  }
  for (const auto& e : std::filesystem::directory_iterator(dir / "frames")) {
    EXPECT_EQ(e.path().extension(), ".png") << e.path();
    EXPECT_NO_THROW(testing::read_png(e.path()));
  }
}

}  // namespace
}  // namespace trackbench::render
