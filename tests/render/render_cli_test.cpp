// The pictures as a user gets them from `trackbench compare --frames`: the legend names the
// reference and the run, the time is written, frames are the same bytes run to run, and a
// missing font is one line and a non-zero exit.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "render/renderer.h"
#include "render/text.h"
#include "tests/render/png_decode.h"
#include "tests/render/text_match.h"
#include "tests/sim/cli_helpers.h"
#include "tests/support/test_paths.h"

namespace trackbench::render {
namespace {

namespace fs = std::filesystem;
using testing::find_label;
using testing::render_label;

const std::string kTable1 = trackbench::testing::source_dir() + "/scenarios/paper/table1.yaml";
const std::string kCircle = trackbench::testing::source_dir() + "/scenarios/paper/circle_polar.yaml";
const Eigen::Vector3f kWhite{1.0f, 1.0f, 1.0f};

Font& font(int px) {
  static std::map<int, Font> fonts;
  if (auto it = fonts.find(px); it != fonts.end()) return it->second;
  return fonts.emplace(px, Font(find_font(), px)).first->second;
}

// Table I for 2 s with a frame every second: frames at t = 0, 1, 2 for polar and lqr. Once per
// process, into a folder of the test's own: ctest runs each test in a process of its own, in
// parallel, and a shared folder would be rewritten under another test's feet.
const fs::path& table1_run() {
  static const fs::path dir = [] {
    const fs::path d = trackbench::testing::fresh_dir(
        std::string("render_cli_table1_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    const auto r = trackbench::testing::run_cli("compare " + kTable1 + " --out " + d.string() +
                                                " --quiet --frames --no-plots --no-report -j 1 --set duration_s=2 "
                                                "--set render.every_s=1");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return d;
  }();
  return dir;
}

TEST(RenderCli, Table1FrameLegendReadsReferenceAndTheRunNameWithTheTime) {
  // 640 x 480 frames: 13 px labels on the white legend and title cards.
  for (const std::string run : {"polar", "lqr"}) {
    const Image frame = testing::read_png(table1_run() / run / "frames" / "frame_000001.png");
    ASSERT_EQ(frame.width, 640);
    EXPECT_TRUE(find_label(frame, render_label(font(13), "reference", kWhite), 0, 0, 240, 120)) << run;
    EXPECT_TRUE(find_label(frame, render_label(font(13), run, kWhite), 0, 0, 240, 120)) << run;
    EXPECT_TRUE(find_label(frame, render_label(font(13), run, kWhite), 400, 0, 640, 80)) << run << " title";
    EXPECT_TRUE(find_label(frame, render_label(font(13), "t = 1.00 s", kWhite), 400, 0, 640, 80)) << run;
  }
}

TEST(RenderCli, Table1TrajectoryImageHasTheLegendScaleBarAndEndTime) {
  // trajectory.png is 1200 x 900: labels scale with the height, 13 * 900 / 480 = 24 px.
  const Image img = testing::read_png(table1_run() / "polar" / "trajectory.png");
  ASSERT_EQ(img.height, 900);
  EXPECT_TRUE(find_label(img, render_label(font(24), "reference", kWhite), 0, 0, 400, 250));
  EXPECT_TRUE(find_label(img, render_label(font(24), "polar", kWhite), 0, 0, 400, 250));
  EXPECT_TRUE(find_label(img, render_label(font(24), "t = 2.00 s", kWhite), 800, 0, 1200, 150));
  // The scale bar's label ends in " m", bottom right; its length depends on the view, so
  // look for the unit alone.
  EXPECT_TRUE(find_label(img, render_label(font(24), "m", kWhite), 900, 600, 1200, 900));
}

TEST(RenderCli, Table1RobotIsDrawnInAColourOfItsOwn) {
  // Frame 0: the robot at the start, in the middle of the view, covers most of the centre.
  // The URDF paints its deck (0.15, 0.35, 0.75), next to the reference's blue (31, 97, 217);
  // the commonest colour there that is not ground or grid must be far from both paths'.
  const Image frame = testing::read_png(table1_run() / "polar" / "frames" / "frame_000000.png");
  std::map<std::array<int, 3>, int> count;
  for (int y = 160; y < 320; ++y)
    for (int x = 220; x < 420; ++x) {
      const auto* p = frame.pixel(x, y);
      const std::array<int, 3> c{p[0], p[1], p[2]};
      if (c[0] > 150 && c[1] > 150 && c[2] > 150) continue;  // ground (245, 245, 240), grid (184, 186, 191)
      ++count[c];
    }
  ASSERT_FALSE(count.empty());
  const auto body = std::max_element(count.begin(), count.end(), [](const auto& a, const auto& b) {
                      return a.second < b.second;
                    })->first;
  const auto dist = [&](int r, int g, int b) { return std::hypot(body[0] - r, body[1] - g, body[2] - b); };
  EXPECT_GT(count.at(body), 2000) << "the robot should fill much of the centre";
  EXPECT_GT(dist(31, 97, 217), 80.0) << body[0] << " " << body[1] << " " << body[2];
  EXPECT_GT(dist(242, 128, 13), 80.0);
}

TEST(RenderCli, FramesAreTheSameBytesWhenTheSameScenarioRunsAgain) {
  const fs::path again = trackbench::testing::fresh_dir("render_cli_table1_again");
  const auto r = trackbench::testing::run_cli("compare " + kTable1 + " --out " + again.string() +
                                              " --quiet --frames --no-plots --no-report -j 2 --set duration_s=2 "
                                              "--set render.every_s=1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const std::string f : {"polar/frames/frame_000000.png", "polar/frames/frame_000002.png",
                              "lqr/frames/frame_000001.png", "polar/trajectory.png"})
    EXPECT_EQ(trackbench::testing::read_text(table1_run() / f), trackbench::testing::read_text(again / f)) << f;
}

TEST(RenderCli, AMissingFontIsOneLineAndANonZeroExitBeforeAnyFrame) {
  const fs::path dir = trackbench::testing::fresh_dir("render_cli_no_font");
  const auto r = trackbench::testing::run_cli("run " + kCircle + " --out " + dir.string() +
                                              " --quiet --frames --set duration_s=1");
  ASSERT_EQ(r.exit_code, 0) << r.output;  // the control: with the font it works
  const fs::path bad = trackbench::testing::fresh_dir("render_cli_no_font_bad");
  const auto missing = trackbench::testing::run_cli(
      "run " + kCircle + " --out " + (bad / "run").string() + " --quiet --frames --set duration_s=1",
      "TRACKBENCH_FONT=/nonexistent/DejaVuSans.ttf");
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_EQ(missing.output, "trackbench: error: TRACKBENCH_FONT=/nonexistent/DejaVuSans.ttf: no such font file\n");
  EXPECT_FALSE(fs::exists(bad / "run" / "frames"));
  // Without text no font is needed.
  const auto no_text = trackbench::testing::run_cli("run " + kCircle + " --out " + (bad / "plain").string() +
                                                        " --quiet --frames --set duration_s=1 --set render.text=false",
                                                    "TRACKBENCH_FONT=/nonexistent/DejaVuSans.ttf");
  EXPECT_EQ(no_text.exit_code, 0) << no_text.output;
  EXPECT_TRUE(fs::exists(bad / "plain" / "trajectory.png"));
}

// The robot's pixels in the middle of a top-view frame: what is not ground, grid, a path or an
// axis (each within 60 of its palette colour, 0-255).
std::vector<bool> robot_mask(const Image& img) {
  const std::array<std::array<int, 3>, 6> background{{{245, 245, 240}, {184, 186, 191}, {222, 230, 240},
                                                      {31, 97, 217}, {242, 128, 13}, {217, 38, 38}}};
  std::vector<bool> mask(static_cast<std::size_t>(img.width * img.height), false);
  for (int y = 100; y < img.height - 60; ++y)
    for (int x = 180; x < img.width - 180; ++x) {
      const auto* p = img.pixel(x, y);
      bool robot = true;
      for (const auto& c : background)
        robot = robot && std::hypot(p[0] - c[0], p[1] - c[1], p[2] - c[2]) > 60.0;
      mask[static_cast<std::size_t>(y * img.width + x)] = robot;
    }
  return mask;
}

TEST(RenderCli, AMeshRobotIsDrawnWhereDiffbotsPrimitivesOfTheSameSizeAreInItsMeshesColours) {
  // tests/sim/fixtures/make_mesh_robot.py writes diffbot's geometry as meshes: the deck a binary
  // STL in millimetres (scale 0.001), the wheels COLLADA in centimetres. Frame 0 of both robots
  // from the same top camera: their silhouettes must match (a wrong scale, unit or origin moves
  // or resizes them by tens of pixels), and the colours are the URDF's for the deck (0.55, 0.35,
  // 0.15) and the file's own yellow (0.9, 0.85, 0.1) for the wheels, which have no URDF material.
  const fs::path gen = trackbench::testing::fresh_dir("render_cli_mesh_robot");
  ASSERT_EQ(trackbench::testing::run_shell("/usr/bin/python3 " + trackbench::testing::source_dir() +
                                           "/tests/sim/fixtures/make_mesh_robot.py " + gen.string())
                .exit_code,
            0);
  const std::string common = " --quiet --frames --set duration_s=0.1 --set render.every_s=1";
  const std::string straight = trackbench::testing::source_dir() + "/scenarios/open_loop_straight.yaml";
  auto r = trackbench::testing::run_cli("run " + straight + " --out " + (gen / "mesh").string() + common +
                                        " --set robot.urdf=" + (gen / "ws/src/meshbot/urdf/meshbot.urdf").string() +
                                        " --set robot.package_path=" + (gen / "ws").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = trackbench::testing::run_cli("run " + straight + " --out " + (gen / "diffbot").string() + common);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Image mesh = testing::read_png(gen / "mesh" / "frames" / "frame_000000.png");
  const Image prim = testing::read_png(gen / "diffbot" / "frames" / "frame_000000.png");
  ASSERT_EQ(mesh.width, prim.width);
  const auto a = robot_mask(mesh), b = robot_mask(prim);
  std::size_t both = 0, either = 0, brown = 0, yellow = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    both += a[i] && b[i];
    either += a[i] || b[i];
    if (!a[i]) continue;
    const auto* p = mesh.rgb.data() + 3 * i;
    // Lit by the shader's 0.32 + 0.60 key + 0.22 fill: the deck's top reads about (140, 90, 38).
    if (p[0] > p[1] + 30 && p[1] > p[2] + 30) ++brown;
    if (p[0] > 150 && p[1] > 140 && p[2] < 90) ++yellow;
  }
  // The deck is 0.40 x 0.46 m, about 120 x 140 px in this view: some 16 000 px.
  EXPECT_GT(either, 10000u);
  EXPECT_GT(static_cast<double>(both) / static_cast<double>(either), 0.97);
  EXPECT_GT(brown, 10000u);
  // Each wheel's tread seen from above, 0.12 x 0.03 m: about 36 x 9 px.
  EXPECT_GT(yellow, 300u);
}

}  // namespace
}  // namespace trackbench::render
