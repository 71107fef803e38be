// The ground's boxes in the pictures of a run (trackbench run --frames): a frame and
// trajectory.png with a box differ from those of the empty floor where the box is, in its
// colour, and nowhere else.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "render/camera.h"
#include "render/renderer.h"
#include "tests/render/png_decode.h"
#include "tests/sim/cli_helpers.h"

namespace trackbench::render {
namespace {

namespace fs = std::filesystem;

// The robot at rest at the origin (zero command), a reference line to x = 1.5 m, one frame at
// t = 0 from a fixed camera: with and without a box, the same picture but for the box.
constexpr const char* kStill = R"(duration_s: 0.5
reference: {type: line, speed_mps: 3.0}
controller: {name: open_loop, mode: twist, schedule: [[0, 0, 0]]}
render:
  enabled: true
  every_s: 10
  width: 320
  height: 240
  camera: fixed
  camera_position: [-0.5, -1.0, 1.0]
  camera_target: [0.8, 0.4, 0.0]
  fov_deg: 50
  trajectory_width: 600
  trajectory_height: 400
)";

fs::path run_still(const std::string& name, const std::string& boxes) {
  const fs::path dir = trackbench::testing::fresh_dir("ground_render_" + name);
  const std::string file = trackbench::testing::write_text(dir / "s.yaml", std::string(kStill) + boxes);
  const auto r = trackbench::testing::run_cli("run " + file + " --quiet --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return dir / "out";
}

Eigen::Vector3f pixel(const Image& img, int x, int y) {
  const std::size_t i =
      (static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) + static_cast<std::size_t>(x)) * 3;
  return Eigen::Vector3f(img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]);
}

struct Difference {
  std::vector<Eigen::Vector2i> where;  // pixels that differ by more than `threshold` in a channel
  Eigen::AlignedBox2i bounds;
};
Difference difference(const Image& a, const Image& b, float threshold = 10.0f) {
  Difference d;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      if ((pixel(a, x, y) - pixel(b, x, y)).cwiseAbs().maxCoeff() > threshold) {
        d.where.emplace_back(x, y);
        d.bounds.extend(Eigen::Vector2i(x, y));
      }
  return d;
}

TEST(GroundRender, AFrameWithABoxDiffersFromTheEmptyFloorsOnlyWhereTheBoxProjectsAndInItsColour) {
  // A 0.3 x 0.2 x 0.15 m box at (1.0, 0.6), turned by 0.4 rad, on the level floor.
  const fs::path flat = run_still("frame_flat", "");
  const fs::path boxed = run_still(
      "frame_box", "ground:\n  boxes:\n    - {size_m: [0.3, 0.2, 0.15], position_m: [1.0, 0.6], yaw_rad: 0.4}\n");
  const Image a = testing::read_png(flat / "frames" / "frame_000000.png");
  const Image b = testing::read_png(boxed / "frames" / "frame_000000.png");
  ASSERT_EQ(a.width, 320);
  ASSERT_EQ(b.width, 320);

  // Where its eight corners land through the scenario's camera.
  const Camera camera = Camera::look_at({-0.5, -1.0, 1.0}, {0.8, 0.4, 0.0}, 50.0, 320.0 / 240.0);
  const Eigen::Isometry3d pose =
      Eigen::Translation3d(1.0, 0.6, 0.075) * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ());
  Eigen::AlignedBox2d projected;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d corner(i & 1 ? 0.15 : -0.15, i & 2 ? 0.1 : -0.1, i & 4 ? 0.075 : -0.075);
    Eigen::Vector2d px;
    ASSERT_TRUE(project_to_pixel(camera, pose * corner, 320, 240, &px));
    projected.extend(px);
  }
  const Difference d = difference(a, b);
  ASSERT_FALSE(d.where.empty());
  // Nowhere far from it: every changed pixel inside the corners' bounding rectangle, give or take
  // the 2 px of an anti-aliased edge.
  const Eigen::AlignedBox2d allowed(projected.min() - Eigen::Vector2d::Constant(2.0),
                                    projected.max() + Eigen::Vector2d::Constant(2.0));
  for (const auto& p : d.where) EXPECT_TRUE(allowed.contains(p.cast<double>())) << p.transpose();
  // Where it is: a box's outline fills more than half of that rectangle (a hexagon here).
  EXPECT_GT(static_cast<double>(d.where.size()), 0.5 * projected.volume());
  // In its colour: the faces are kObstacle times a shade (sun, fill, ambient; nothing saturates),
  // so its direction in RGB. 8-bit rounding of the darkest face moves it by < 0.03 rad; edge
  // pixels mixed with the floor (a few percent) are the rest.
  int in_colour = 0;
  for (const auto& p : d.where) {
    const Eigen::Vector3f c = pixel(b, p.x(), p.y());
    const float cos_angle = c.normalized().dot(palette::kObstacle.normalized());
    if (cos_angle > std::cos(0.04f)) ++in_colour;
  }
  EXPECT_GT(in_colour, 0.85 * static_cast<double>(d.where.size()));
}

TEST(GroundRender, OnASlopeThePathIsDrawnOnTheTiltedPlaneWhereTheCameraSeesItsPoints) {
  // Uphill along +x at 0.3 rad: the reference line's point at x = 1 m lies at z = tan(0.3) =
  // 0.309 m. Through the scenario's camera that point is reference blue on the slope, and is not
  // on the level floor (there the line passes 0.309 m lower, tens of pixels down the image).
  const fs::path level = run_still("slope_level", "");
  const fs::path sloped = run_still("slope", "ground:\n  slope_rad: 0.3\n");
  const Image a = testing::read_png(level / "frames" / "frame_000000.png");
  const Image b = testing::read_png(sloped / "frames" / "frame_000000.png");
  const Camera camera = Camera::look_at({-0.5, -1.0, 1.0}, {0.8, 0.4, 0.0}, 50.0, 320.0 / 240.0);
  const Eigen::Vector3f blue = palette::kReference * 255.0f;
  const auto blue_near = [&](const Image& img, const Eigen::Vector3d& world) {
    Eigen::Vector2d px;
    if (!project_to_pixel(camera, world, img.width, img.height, &px)) return false;
    // The 3 px ribbon: its centre pixel, or one beside it when the point falls on its edge.
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if ((pixel(img, static_cast<int>(px.x()) + dx, static_cast<int>(px.y()) + dy) - blue).cwiseAbs().maxCoeff() <=
            12.0f)
          return true;
    return false;
  };
  for (const double x : {0.6, 1.0, 1.4}) {
    const Eigen::Vector3d on_slope(x, 0.0, std::tan(0.3) * x);
    EXPECT_TRUE(blue_near(b, on_slope)) << x;
    EXPECT_FALSE(blue_near(a, on_slope)) << x;
    EXPECT_TRUE(blue_near(a, Eigen::Vector3d(x, 0.0, 0.0))) << x;  // the level floor's, where it should be
  }
}

TEST(GroundRender, TrajectoryPngShowsABoxFootprintAsAFilledRectangleInItsColourOnThePath) {
  // 0.3 m along x by 0.1 m across, centred on the reference line at x = 0.75 m: inside the
  // picture's extent without it (the line to 1.5 m, the wheels at +-0.275 m), so the framing is
  // the same and the two pictures differ by the footprint alone.
  const fs::path flat = run_still("top_flat", "");
  const fs::path boxed =
      run_still("top_box", "ground:\n  boxes:\n    - {size_m: [0.3, 0.1, 0.05], position_m: [0.75, 0.0]}\n");
  const Image a = testing::read_png(flat / "trajectory.png");
  const Image b = testing::read_png(boxed / "trajectory.png");
  ASSERT_EQ(a.width, 600);
  const Difference d = difference(a, b);
  ASSERT_FALSE(d.where.empty());
  // One solid rectangle, three times as wide as tall (the reference line drawn over it takes a
  // strip out of the middle: most of it, not all, is filled).
  const Eigen::Vector2i size = d.bounds.sizes() + Eigen::Vector2i::Ones();
  EXPECT_NEAR(static_cast<double>(size.x()) / size.y(), 3.0, 0.3) << size.transpose();
  EXPECT_GT(static_cast<double>(d.where.size()), 0.75 * size.x() * size.y());
  // Centred across the reference line: the row where the empty floor's picture is bluest.
  const Eigen::Vector3f blue = palette::kReference * 255.0f;
  int line_row = -1, best_count = 0;
  for (int y = 0; y < a.height; ++y) {
    int n = 0;
    for (int x = 0; x < a.width; ++x) n += (pixel(a, x, y) - blue).cwiseAbs().maxCoeff() <= 8.0f ? 1 : 0;
    if (n > best_count) {
      best_count = n;
      line_row = y;
    }
  }
  ASSERT_GT(best_count, 0);
  EXPECT_NEAR(0.5 * (d.bounds.min().y() + d.bounds.max().y()), line_row, 2.0);
  // Flat kObstacle to 8-bit rounding, but on the anti-aliased rim of the rectangle and on the
  // anti-aliased edges of the 3 px reference line drawn over it (within 3 rows of its centre).
  const Eigen::Vector3f obstacle = palette::kObstacle * 255.0f;
  int exact = 0;
  for (const auto& p : d.where) {
    if ((pixel(b, p.x(), p.y()) - obstacle).cwiseAbs().maxCoeff() <= 2.0f) {
      ++exact;
      continue;
    }
    const bool rim = p.x() == d.bounds.min().x() || p.x() == d.bounds.max().x() || p.y() == d.bounds.min().y() ||
                     p.y() == d.bounds.max().y();
    EXPECT_TRUE(rim || std::abs(p.y() - line_row) <= 3) << p.transpose();
  }
  EXPECT_GT(exact, 0.7 * static_cast<double>(d.where.size()));
}

}  // namespace
}  // namespace trackbench::render
