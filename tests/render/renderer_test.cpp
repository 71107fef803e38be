#include "render/renderer.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <set>

#include "tests/render/png_decode.h"
#include "tests/render/test_scene.h"
#include "tests/support/test_paths.h"

namespace trackbench::render {
namespace {

using testing::demo_robot;
using testing::link_poses;

Renderer& shared_renderer() {
  static Renderer r(demo_robot(), 4, 1);
  return r;
}

std::array<int, 3> rgb_at(const Image& img, double x, double y) {
  const auto* p = img.pixel(static_cast<int>(x), static_cast<int>(y));
  return {p[0], p[1], p[2]};
}

// The chassis colour under the shader's lighting: k = 0.35 + 0.65 max(n . l, 0) scales the
// URDF colour, so whatever the face, red stays dominant and green, blue stay small.
bool looks_like_body(const std::array<int, 3>& c) { return c[0] > 120 && c[1] < 60 && c[2] < 60; }

bool is_ground(const std::array<int, 3>& c) {
  // palette::kGround = (0.96, 0.96, 0.94), drawn unlit: (245, 245, 240) up to rounding.
  return std::abs(c[0] - 245) <= 1 && std::abs(c[1] - 245) <= 1 && std::abs(c[2] - 240) <= 1;
}

TEST(Renderer, UsesLlvmpipeWithACoreContext) {
  const Renderer& r = shared_renderer();
  EXPECT_NE(r.gl_renderer().find("llvmpipe"), std::string::npos) << r.gl_renderer();
  EXPECT_NE(r.gl_version().find("Core"), std::string::npos) << r.gl_version();
}

TEST(Renderer, TopViewShowsTheChassisWhereTheProjectionPutsIt) {
  // Robot at (0.7, -0.4) heading 30 deg; top view centred on the origin, 4 m x 3 m in
  // 640 x 480 px, so 160 px per metre, world (X, Y) -> pixel (320 + 160 X, 240 - 160 Y).
  SceneFrame f;
  f.link_poses = link_poses(0.7, -0.4, M_PI / 6);
  const Camera cam = Camera::top({0.0, 0.0}, 2.0, 1.5);
  DrawOptions opts;
  opts.legend = false;
  const Image img = shared_renderer().render(f, cam, 640, 480, opts);
  const auto dir = trackbench::testing::scratch_dir("tests/render", "top_view");
  write_png(dir / "frame.png", img);
  const Image png = testing::read_png(dir / "frame.png");
  ASSERT_EQ(png.width, 640);
  ASSERT_EQ(png.height, 480);
  ASSERT_EQ(png.rgb, img.rgb);  // lossless round trip

  // Chassis centre: base (0.7, -0.4) + R(30 deg) (-0.08, 0) = (0.7 - 0.0693, -0.4 - 0.04).
  const Eigen::Vector2d chassis(0.7 - 0.08 * std::cos(M_PI / 6), -0.4 - 0.08 * std::sin(M_PI / 6));
  const double px = 320 + 160 * chassis.x(), py = 240 - 160 * chassis.y();
  EXPECT_TRUE(looks_like_body(rgb_at(png, px, py))) << px << "," << py;
  // A mid-cell ground point far from the robot, the grid and the axes: (-1.5, 0.5).
  EXPECT_TRUE(is_ground(rgb_at(png, 320 - 160 * 1.5, 240 - 160 * 0.5)));
  // The chassis is 0.5 x 0.42 m = 80 x 67 px: some 5000 body pixels, none far from it.
  int body = 0, far_body = 0;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x)
      if (looks_like_body(rgb_at(png, x, y))) {
        ++body;
        // The red world x axis (0.3 m from the origin along +x: pixels 320..368, row 240)
        // is the only other red thing in the picture.
        const bool on_x_axis = x >= 318 && x <= 370 && std::abs(y - 240) <= 3;
        if (std::hypot(x - px, y - py) > 60 && !on_x_axis) ++far_body;
      }
  EXPECT_GT(body, 4000);
  EXPECT_LT(body, 6000);
  EXPECT_EQ(far_body, 0);
}

TEST(Renderer, PerspectiveViewShowsTheChassisWhereAPinholeModelPutsIt) {
  // Pinhole projection computed here from the documented convention (vertical fov, world z
  // up): a point at depth zc along the view axis lands (H/2) / tan(fov/2) * (xc, yc) / zc
  // pixels from the image centre.
  // Low and looking slightly down, so the horizon (and the sky above it) is in the picture.
  const Eigen::Vector3d eye(-2.5, -1.5, 0.8), target(0.0, 0.0, 0.3);
  const double fov = 40.0 * M_PI / 180.0;
  const int w = 640, h = 480;
  SceneFrame f;
  f.link_poses = link_poses(0.2, 0.1, -0.5);
  f.reference_path = testing::circle();
  const Image img = shared_renderer().render(f, Camera::look_at(eye, target, 40.0, double(w) / h), w, h);
  write_png(trackbench::testing::scratch_dir("tests/render", "perspective") / "frame.png", img);  // for a look by eye

  const Eigen::Vector3d top_of_chassis =
      f.link_poses[0] * (testing::kChassisCentre + Eigen::Vector3d(0, 0, testing::kChassisSize.z() / 2));
  const Eigen::Vector3d fwd = (target - eye).normalized();
  const Eigen::Vector3d right = fwd.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d up = right.cross(fwd);
  const Eigen::Vector3d d = top_of_chassis - eye;
  const double focal = (h / 2.0) / std::tan(fov / 2.0);
  const double px = w / 2.0 + focal * d.dot(right) / d.dot(fwd);
  const double py = h / 2.0 - focal * d.dot(up) / d.dot(fwd);
  EXPECT_TRUE(looks_like_body(rgb_at(img, px, py))) << px << "," << py;
  // The sky above the horizon: top-right corner.
  const auto sky = rgb_at(img, w - 2, 2);
  EXPECT_NEAR(sky[0], 222, 1);  // palette::kSky = (0.87, 0.90, 0.94)
  EXPECT_NEAR(sky[2], 240, 1);
  std::set<int> colours;
  for (std::size_t i = 0; i < img.rgb.size(); i += 3)
    colours.insert(img.rgb[i] << 16 | img.rgb[i + 1] << 8 | img.rgb[i + 2]);
  EXPECT_GT(colours.size(), 50u);  // lit faces and anti-aliased edges: not a blank image
}

TEST(Renderer, DrawsReferenceAndDrivenPathsInTheirColours) {
  SceneFrame f;
  f.reference_path = {{-1.0, 0.5}, {1.0, 0.5}};
  f.driven_path = {{-1.0, -0.5}, {1.0, -0.5}};
  f.link_poses = link_poses(0.0, -1.2, 0.0);
  DrawOptions opts;
  opts.legend = false;
  const Image img = shared_renderer().render(f, Camera::top({0, 0}, 2.0, 1.5), 640, 480, opts);
  // (0.5, 0.5) -> (400, 160); (0.5, -0.5) -> (400, 320). Paths are 3 px wide.
  const auto ref = rgb_at(img, 400, 160), drv = rgb_at(img, 400, 320);
  EXPECT_NEAR(ref[2], 0.85 * 255, 2);
  EXPECT_NEAR(ref[0], 0.12 * 255, 2);
  EXPECT_NEAR(drv[0], 0.95 * 255, 2);
  EXPECT_NEAR(drv[2], 0.05 * 255, 2);
}

TEST(Renderer, RejectsAFrameWithTooFewLinkPoses) {
  SceneFrame f;
  f.link_poses = {Eigen::Isometry3d::Identity()};
  EXPECT_THROW(shared_renderer().render(f, Camera::top({0, 0}, 1, 1), 32, 32), std::invalid_argument);
}

TEST(Renderer, RendersAnotherSizeAfterTheFirst) {
  SceneFrame f;
  f.link_poses = link_poses(0, 0, 0);
  const Image a = shared_renderer().render(f, Camera::top({0, 0}, 1, 1), 100, 100);
  const Image b = shared_renderer().render(f, Camera::top({0, 0}, 2, 1), 200, 100);
  EXPECT_EQ(a.rgb.size(), 100u * 100 * 3);
  EXPECT_EQ(b.rgb.size(), 200u * 100 * 3);
}

}  // namespace
}  // namespace trackbench::render

namespace trackbench::render {
namespace {

TEST(Renderer, GivesTheSameBytesForTheSameFrame) {
  // Frames are a pure function of the SceneFrame and the camera: a re-run renders the same
  // files.
  const auto ref = testing::circle();
  const SceneFrame f = testing::circle_frame(0.4, ref);
  const Camera cam = fit_top_camera(scene_points(f), 4.0 / 3.0, 0.4);
  const Image a = shared_renderer().render(f, cam, 320, 240);
  const Image b = shared_renderer().render(f, cam, 320, 240);
  EXPECT_EQ(a.rgb, b.rgb);
}

TEST(Renderer, AFrameFarFromTheOriginOrMillionsOfMetresWideReturnsAtOnce) {
  // The grid was drawn by `for (x = lo; x <= hi; x += 1.0)`: past 2^53 m, x + 1.0 == x and the
  // loop never ended (a robot at x = 1e20), and a top view 1e6 m wide drew two million lines
  // (a minute a frame). The scenario loader refuses such positions now; the renderer still
  // must not hang on what a run can reach. Each of these frames takes milliseconds; the bound
  // is a thousand times that, so a loaded machine cannot fail it and the old loop cannot pass.
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  DrawOptions opts;
  opts.legend = false;
  SceneFrame far;
  far.link_poses = link_poses(1e20, 0.0, 0.0);
  const Eigen::Isometry3d base = far.link_poses[0];
  shared_renderer().render(far, fit_top_camera(scene_points(far), 4.0 / 3.0, 1.0), 160, 120, opts);
  shared_renderer().render(far, chase_camera(base, 1.5, 1.0, 60.0, 4.0 / 3.0), 160, 120, opts);
  shared_renderer().render(far, Camera::look_at({1e20, -3.0, 2.0}, {1e20, 0.0, 0.0}, 60.0, 4.0 / 3.0), 160, 120, opts);
  SceneFrame wide;
  wide.link_poses = link_poses(0.0, 0.0, 0.0);
  wide.reference_path = {{0.0, 0.0}, {1e6, 0.0}};
  shared_renderer().render(wide, fit_top_camera(scene_points(wide), 4.0 / 3.0, 1.0), 160, 120, opts);
  shared_renderer().render(wide, chase_camera(wide.link_poses[0], 1.5, 1.0, 60.0, 4.0 / 3.0), 160, 120, opts);
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 30.0);
}

TEST(Renderer, SupersamplingBlendsTheEdgesAndKeepsTheFlatColoursAndTheLayout) {
  // A circle in the top view without the robot: drawn plain, every pixel is one of the five
  // flat colours (ground, grid, x and y axes, reference); supersampled 2 x 2, the edges get
  // the mixtures in between, while a mid-cell ground pixel keeps its exact colour and the
  // circle stays where it was (its rightmost column at x = 1 m -> 320 + 160 = 480 px).
  // Pixel (100, 200) is world (-1.375, 0.25), inside a grid cell.
  SceneFrame f;
  f.reference_path = testing::circle(400, 1.0);
  for (auto& p : f.reference_path) p.y() -= 1.0;  // centred on the origin
  DrawOptions opts;
  opts.legend = false;
  opts.text = false;  // glyphs are anti-aliased in both
  opts.draw_robot = false;
  opts.msaa_samples = 0;
  const Camera cam = Camera::top({0.0, 0.0}, 2.0, 1.5);  // 160 px per metre
  const Image plain = shared_renderer().render(f, cam, 640, 480, opts);
  opts.supersample = 2;
  const Image smooth = shared_renderer().render(f, cam, 640, 480, opts);
  ASSERT_EQ(smooth.width, 640);
  ASSERT_EQ(smooth.height, 480);
  const auto colours = [](const Image& img) {
    std::set<int> c;
    for (std::size_t i = 0; i < img.rgb.size(); i += 3)
      c.insert(img.rgb[i] << 16 | img.rgb[i + 1] << 8 | img.rgb[i + 2]);
    return c.size();
  };
  EXPECT_LE(colours(plain), 5u);
  // Four samples a pixel mix two colours that meet in 1, 2 or 3 quarters: at least three new
  // colours along the circle's edges and three along the grid lines'.
  EXPECT_GE(colours(smooth), colours(plain) + 6);
  EXPECT_EQ(rgb_at(plain, 100, 200), rgb_at(smooth, 100, 200));
  EXPECT_TRUE(is_ground(rgb_at(smooth, 100, 200)));
  const auto rightmost_blue = [](const Image& img) {
    int right = -1;
    for (int x = 0; x < img.width; ++x)
      if (img.pixel(x, 240)[2] > img.pixel(x, 240)[0] + 60) right = x;  // blue dominates
    return right;
  };
  EXPECT_NEAR(rightmost_blue(plain), 481, 1);  // 3 px wide around 480
  EXPECT_NEAR(rightmost_blue(smooth), rightmost_blue(plain), 1);
}

TEST(PngFilter, RejectsAnUnknownFilterName) {
  EXPECT_EQ(png_filter_from("sub"), PngFilter::kSub);
  EXPECT_THROW(png_filter_from("fast"), std::invalid_argument);
}

}  // namespace
}  // namespace trackbench::render
