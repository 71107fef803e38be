#include "render/camera.h"

#include <gtest/gtest.h>

namespace trackbench::render {
namespace {

TEST(Camera, TopViewPutsWorldXRightAndWorldYUp) {
  // Centre (1, 2), 4 m x 3 m visible in 400 x 300 px: 100 px per metre, image centre (200, 150).
  const Camera c = Camera::top({1.0, 2.0}, 2.0, 1.5);
  Eigen::Vector2d px;
  ASSERT_TRUE(project_to_pixel(c, {1.0, 2.0, 0.0}, 400, 300, &px));
  EXPECT_NEAR(px.x(), 200.0, 1e-9);
  EXPECT_NEAR(px.y(), 150.0, 1e-9);
  ASSERT_TRUE(project_to_pixel(c, {2.0, 2.5, 0.0}, 400, 300, &px));  // +1 m x, +0.5 m y
  EXPECT_NEAR(px.x(), 300.0, 1e-9);
  EXPECT_NEAR(px.y(), 100.0, 1e-9);  // up the image
}

TEST(Camera, FitTopKeepsEveryPointInViewWithoutStretching) {
  const std::vector<Eigen::Vector2d> pts = {{-1, 0}, {1, 2}, {0.5, -0.3}};
  const Camera c = fit_top_camera(pts, 640.0 / 480.0, 0.3);
  for (const auto& p : pts) {
    Eigen::Vector2d px;
    EXPECT_TRUE(project_to_pixel(c, {p.x(), p.y(), 0.0}, 640, 480, &px)) << p.transpose();
  }
  // Same metres per pixel on both axes: P(0,0) / P(1,1) = height / width.
  EXPECT_NEAR(c.projection(0, 0) / c.projection(1, 1), 480.0 / 640.0, 1e-12);
}

TEST(Camera, LookAtPutsTheTargetInTheImageCentre) {
  const Camera c = Camera::look_at({-3, -2, 2}, {0.5, 0.5, 0}, 45.0, 4.0 / 3.0);
  Eigen::Vector2d px;
  ASSERT_TRUE(project_to_pixel(c, {0.5, 0.5, 0}, 640, 480, &px));
  EXPECT_NEAR(px.x(), 320.0, 1e-9);
  EXPECT_NEAR(px.y(), 240.0, 1e-9);
  // A point above the target appears higher in the image (world z up).
  ASSERT_TRUE(project_to_pixel(c, {0.5, 0.5, 0.5}, 640, 480, &px));
  EXPECT_LT(px.y(), 240.0);
}

TEST(Camera, ChaseSitsBehindTheRobotAndAboveIt) {
  // Robot at (2, 1) heading +y: the camera is 1.8 m behind (-y) and 1 m up.
  const Eigen::Isometry3d base =
      Eigen::Translation3d(2, 1, 0.06) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()) *
      Eigen::Isometry3d::Identity();
  const Camera c = chase_camera(base, 1.8, 1.0, 50.0, 4.0 / 3.0);
  EXPECT_NEAR(c.eye.x(), 2.0, 1e-9);
  EXPECT_NEAR(c.eye.y(), 1.0 - 1.8, 1e-9);
  EXPECT_NEAR(c.eye.z(), 1.0, 1e-9);
  Eigen::Vector2d px;
  EXPECT_TRUE(project_to_pixel(c, base.translation(), 640, 480, &px));
  EXPECT_NEAR(px.x(), 320.0, 1e-6);  // straight ahead of the camera
}

TEST(Camera, StraightDownPerspectiveKeepsTopViewOrientation) {
  const Camera c = Camera::look_at({0, 0, 5}, {0, 0, 0}, 45.0, 1.0);
  Eigen::Vector2d centre, right;
  ASSERT_TRUE(project_to_pixel(c, {0, 0, 0}, 100, 100, &centre));
  ASSERT_TRUE(project_to_pixel(c, {1, 0, 0}, 100, 100, &right));
  EXPECT_GT(right.x(), centre.x());
}

}  // namespace
}  // namespace trackbench::render
