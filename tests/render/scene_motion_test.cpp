// Camera and scene over time: the chase camera's heading lag and the driven path fading with age.
#include <gtest/gtest.h>

#include <cmath>

#include "render/camera.h"
#include "render/renderer.h"
#include "tests/render/test_scene.h"

namespace trackbench::render {
namespace {

double yaw(const Eigen::Isometry3d& p) { return std::atan2(p.linear()(1, 0), p.linear()(0, 0)); }

Eigen::Isometry3d pose(double x, double y, double heading) {
  return Eigen::Translation3d(x, y, 0.06) * Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()) *
         Eigen::Isometry3d::Identity();
}

TEST(ChaseFollower, LagsASharpTurnByTheFirstOrderStep) {
  // tau 0.5 s, frames 0.1 s apart, the robot turns from 0 to 90 deg between two frames:
  // the camera moves 1 - exp(-0.1 / 0.5) = 18.13 % of the way, then 1 - exp(-0.2) of the rest.
  ChaseFollower f(0.5);
  EXPECT_NEAR(yaw(f.follow(pose(0, 0, 0.0), 0.0)), 0.0, 1e-12);
  const double a = 1.0 - std::exp(-0.2);
  const double h1 = yaw(f.follow(pose(0.1, 0, M_PI / 2), 0.1));
  EXPECT_NEAR(h1, a * M_PI / 2, 1e-9);
  EXPECT_NEAR(yaw(f.follow(pose(0.2, 0, M_PI / 2), 0.2)), h1 + a * (M_PI / 2 - h1), 1e-9);
  // The position follows exactly: the robot stays where the camera looks.
  EXPECT_NEAR(f.follow(pose(0.3, 0.7, M_PI / 2), 0.3).translation().y(), 0.7, 1e-12);
}

TEST(ChaseFollower, TurnsTheShortWayAcrossPlusMinusPi) {
  // From 179 deg to -179 deg is +2 deg, not -358 deg: halfway (tau = dt / ln 2) gives 180 deg.
  ChaseFollower f(0.1 / std::log(2.0));
  const double deg = M_PI / 180.0;
  f.follow(pose(0, 0, 179 * deg), 0.0);
  const double h = yaw(f.follow(pose(0, 0, -179 * deg), 0.1));
  EXPECT_NEAR(std::abs(h), 180 * deg, 1e-9);
}

TEST(ChaseFollower, ZeroTimeConstantIsRigid) {
  ChaseFollower f(0.0);
  f.follow(pose(0, 0, 0.0), 0.0);
  EXPECT_NEAR(yaw(f.follow(pose(0, 0, 1.0), 0.1)), 1.0, 1e-12);
}

TEST(PathFade, OlderDrivenPathIsDrawnCloserToTheGround) {
  // A straight driven path along y = 0 from x = -1.8 (t = 0 s) to x = 1.8 (t = 100 s), seen at
  // t = 100 s with path_fade_s = 20: the part older than 40 s is 75 % of the way to the ground
  // colour, the newest 20 s is the driven colour itself.
  SceneFrame f;
  f.t_s = 100.0;
  for (int i = 0; i <= 100; ++i) {
    f.driven_path.emplace_back(-1.8 + 3.6 * i / 100.0, 0.0);
    f.driven_t_s.push_back(i);
  }
  f.link_poses = testing::link_poses(0.0, 1.0, 0.0);
  DrawOptions opts;
  opts.text = false;
  opts.legend = false;
  opts.draw_robot = false;
  opts.path_fade_s = 20.0;
  Renderer r(testing::demo_robot(), 0, 1);
  const Image img = r.render(f, Camera::top({0.0, 0.0}, 2.0, 1.5), 640, 480, opts);
  // World (X, 0) -> pixel (320 + 160 X, 240). Old end X = -1.5 (t = 8 s, age 92 s); new X = 1.5.
  const auto* old_px = img.pixel(80, 240);
  const auto* new_px = img.pixel(560, 240);
  const auto expect = [](const Eigen::Vector3f& c) {
    return std::array<int, 3>{static_cast<int>(std::lround(c.x() * 255)), static_cast<int>(std::lround(c.y() * 255)),
                              static_cast<int>(std::lround(c.z() * 255))};
  };
  const auto driven = expect(palette::kDriven);
  const auto faded = expect(0.25f * palette::kDriven + 0.75f * palette::kGround);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(new_px[k], driven[k], 1) << k;
    EXPECT_NEAR(old_px[k], faded[k], 1) << k;
  }
  // Without fading the old end is the driven colour too.
  opts.path_fade_s = 0.0;
  const Image plain = r.render(f, Camera::top({0.0, 0.0}, 2.0, 1.5), 640, 480, opts);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(plain.pixel(80, 240)[k], driven[k], 1) << k;
}

}  // namespace
}  // namespace trackbench::render
