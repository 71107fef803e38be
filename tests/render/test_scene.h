// A small differential-drive robot and frames of it, for the render tests and benchmarks:
// the paper's geometry (r = 0.06 m, b = 0.275 m) with a chassis box, two wheel cylinders and
// a caster sphere, in the link layout the simulation fills (link 0 = base at axle height).
#pragma once

#include <cmath>
#include <vector>

#include "render/scene.h"

namespace trackbench::render::testing {

constexpr double kWheelRadius = 0.06, kHalfTrack = 0.275, kCasterRadius = 0.03;
inline const Eigen::Vector4f kBodyColour{0.80f, 0.12f, 0.10f, 1.0f};  // red chassis
// The chassis box in the base frame: 0.50 x 0.42 x 0.10 m, its top 0.15 m above the axle.
inline const Eigen::Vector3d kChassisSize{0.50, 0.42, 0.10};
inline const Eigen::Vector3d kChassisCentre{-0.08, 0.0, 0.10};

inline RobotVisual demo_robot() {
  RobotVisual v;
  v.link_names = {"base_link", "left_wheel", "right_wheel", "caster"};
  VisualShape chassis;
  chassis.kind = VisualShape::Kind::kBox;
  chassis.size = kChassisSize;
  chassis.origin = Eigen::Translation3d(kChassisCentre) * Eigen::Isometry3d::Identity();
  chassis.rgba = kBodyColour;
  chassis.link = 0;
  v.shapes.push_back(chassis);
  for (int link : {1, 2}) {
    VisualShape wheel;
    wheel.kind = VisualShape::Kind::kCylinder;
    wheel.size = {kWheelRadius, kWheelRadius, 0.04};
    wheel.rgba = {0.12f, 0.12f, 0.13f, 1.0f};
    wheel.link = link;
    v.shapes.push_back(wheel);
  }
  VisualShape caster;
  caster.kind = VisualShape::Kind::kSphere;
  caster.size = Eigen::Vector3d::Constant(kCasterRadius);
  caster.rgba = {0.55f, 0.55f, 0.58f, 1.0f};
  caster.link = 3;
  v.shapes.push_back(caster);
  return v;
}

inline Eigen::Isometry3d base_pose(double x, double y, double theta) {
  return Eigen::Translation3d(x, y, kWheelRadius) * Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()) *
         Eigen::Isometry3d::Identity();
}

// Link poses of demo_robot() at a planar pose; wheel_angle turns both wheels (only visible
// as the cylinder's facets).
inline std::vector<Eigen::Isometry3d> link_poses(double x, double y, double theta, double wheel_angle = 0.0) {
  const Eigen::Isometry3d base = base_pose(x, y, theta);
  // URDF cylinders lie along local z; the wheel axle is the base's y axis.
  const Eigen::AngleAxisd to_axle(-M_PI / 2.0, Eigen::Vector3d::UnitX());
  const Eigen::AngleAxisd spin(wheel_angle, Eigen::Vector3d::UnitZ());
  std::vector<Eigen::Isometry3d> poses;
  poses.push_back(base);
  poses.push_back(base * Eigen::Translation3d(0, kHalfTrack, 0) * to_axle * spin);
  poses.push_back(base * Eigen::Translation3d(0, -kHalfTrack, 0) * to_axle * spin);
  poses.push_back(base * Eigen::Translation3d(-0.30, 0, kCasterRadius - kWheelRadius) *
                  Eigen::Isometry3d::Identity());
  return poses;
}

// A circle of radius 1 m centred on (0, 1), as in the paper's Table I run, starting at the
// origin heading +x.
inline std::vector<Eigen::Vector2d> circle(int n = 400, double radius = 1.0) {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i <= n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    pts.emplace_back(radius * std::sin(a), radius * (1.0 - std::cos(a)));
  }
  return pts;
}

// The frame at parameter s in [0, 1] of a robot driving the circle with a decaying offset.
inline SceneFrame circle_frame(double s, const std::vector<Eigen::Vector2d>& reference) {
  SceneFrame f;
  f.t_s = s * 20.0;
  f.reference_path = reference;
  const int steps = static_cast<int>(s * 400);
  Eigen::Vector2d p(0, 0);
  double theta = 0.0;
  for (int i = 0; i <= steps; ++i) {
    const double a = 2.0 * M_PI * i / 400.0;
    const double offset = 0.15 * std::exp(-3.0 * i / 400.0);  // starts 15 cm off, converges
    p = {(1.0 + offset) * std::sin(a), 1.0 - (1.0 + offset) * std::cos(a)};
    theta = a;
    f.driven_path.push_back(p);
  }
  f.link_poses = link_poses(p.x(), p.y(), theta, s * 30.0);
  return f;
}

}  // namespace trackbench::render::testing
