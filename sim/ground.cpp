#include "sim/ground.h"

#include <algorithm>
#include <cmath>

namespace trackbench {

namespace {

// The plane's gradient: dz/dx, dz/dy.
Eigen::Vector2d gradient(const Ground& g) {
  return std::tan(g.slope_rad) * Eigen::Vector2d(std::cos(g.uphill_heading_rad), std::sin(g.uphill_heading_rad));
}

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

// Andrew's monotone chain: the convex hull, counter-clockwise, collinear points dropped.
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k > 1 ? k - 1 : k);
  return hull;
}

// Where the polygon lies along `axis`.
std::pair<double, double> project(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& axis) {
  double lo = poly.front().dot(axis), hi = lo;
  for (const auto& p : poly) {
    lo = std::min(lo, p.dot(axis));
    hi = std::max(hi, p.dot(axis));
  }
  return {lo, hi};
}

bool has_separating_edge(const std::vector<Eigen::Vector2d>& edges_of, const std::vector<Eigen::Vector2d>& a,
                         const std::vector<Eigen::Vector2d>& b) {
  for (std::size_t i = 0; i < edges_of.size(); ++i) {
    const Eigen::Vector2d e = edges_of[(i + 1) % edges_of.size()] - edges_of[i];
    const Eigen::Vector2d axis(-e.y(), e.x());
    const auto [a_lo, a_hi] = project(a, axis);
    const auto [b_lo, b_hi] = project(b, axis);
    if (a_hi <= b_lo || b_hi <= a_lo) return true;
  }
  return false;
}

}  // namespace

Eigen::Vector3d Ground::normal() const {
  if (level()) return Eigen::Vector3d::UnitZ();
  const Eigen::Vector2d g = gradient(*this);
  return Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
}

double Ground::height_at(double x, double y) const {
  if (level()) return 0.0;
  return gradient(*this).dot(Eigen::Vector2d(x, y));
}

Eigen::Isometry3d Ground::surface_frame(double x, double y, double yaw) const {
  Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();
  frame.translation() = Eigen::Vector3d(x, y, height_at(x, y));
  if (level()) {
    frame.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return frame;
  }
  // The in-plane direction above the horizontal heading yaw rises by the gradient along it.
  const Eigen::Vector2d along(std::cos(yaw), std::sin(yaw));
  const Eigen::Vector3d x_axis = Eigen::Vector3d(along.x(), along.y(), gradient(*this).dot(along)).normalized();
  const Eigen::Vector3d z_axis = normal();
  frame.linear().col(0) = x_axis;
  frame.linear().col(1) = z_axis.cross(x_axis);
  frame.linear().col(2) = z_axis;
  return frame;
}

Eigen::Isometry3d Ground::box_pose(const GroundBox& box) const {
  return surface_frame(box.position_m.x(), box.position_m.y(), box.yaw_rad) *
         Eigen::Translation3d(0.0, 0.0, box.size_m.z() / 2.0);
}

std::vector<Eigen::Vector2d> Ground::box_footprint(const GroundBox& box) const {
  const Eigen::Isometry3d pose = box_pose(box);
  std::vector<Eigen::Vector2d> corners;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d local((i & 1 ? 0.5 : -0.5) * box.size_m.x(), (i & 2 ? 0.5 : -0.5) * box.size_m.y(),
                                (i & 4 ? 0.5 : -0.5) * box.size_m.z());
    corners.push_back((pose * local).head<2>());
  }
  return convex_hull(std::move(corners));
}

ChassisExcursion::ChassisExcursion(const Ground& ground, const Eigen::Isometry3d& root_at_start)
    : normal_(ground.normal()), start_height_m_(normal_.dot(root_at_start.translation())) {}

void ChassisExcursion::add(const Eigen::Isometry3d& root) {
  // The plane passes through the origin: a point's height above it is n . p.
  const double rise = normal_.dot(root.translation()) - start_height_m_;
  rise_max_m_ = std::max(rise_max_m_, rise);
  rise_min_m_ = std::min(rise_min_m_, rise);
  // The body x (y) axis out of the plane: pitch nose up (roll left side up) is positive.
  const double pitch = std::asin(std::clamp(normal_.dot(root.linear().col(0)), -1.0, 1.0));
  const double roll = -std::asin(std::clamp(normal_.dot(root.linear().col(1)), -1.0, 1.0));
  pitch_max_rad_ = std::max(pitch_max_rad_, std::abs(pitch));
  roll_max_rad_ = std::max(roll_max_rad_, std::abs(roll));
}

std::vector<std::pair<std::string, double>> ChassisExcursion::metrics() const {
  return {{"chassis_rise_max_m", rise_max_m_},
          {"chassis_rise_min_m", rise_min_m_},
          {"chassis_pitch_max_rad", pitch_max_rad_},
          {"chassis_roll_max_rad", roll_max_rad_}};
}

Eigen::AlignedBox2d robot_footprint(const RobotModel& robot, const WheelJoints& wheels, bool wheel_spheres) {
  std::vector<int> wheel_links;
  for (int j : wheels.driven_joints()) wheel_links.push_back(robot.joints[static_cast<std::size_t>(j)].child_link);
  Eigen::AlignedBox2d out;
  for (std::size_t li = 0; li < robot.links.size(); ++li) {
    const LinkModel& link = robot.links[li];
    const Eigen::Isometry3d frame = link_at_rest(robot, static_cast<int>(li));
    const bool wheel = std::find(wheel_links.begin(), wheel_links.end(), static_cast<int>(li)) != wheel_links.end();
    if (wheel && wheel_spheres) {
      const double r = round_collision_radius(link);
      const Eigen::Vector2d c = frame.translation().head<2>();
      out.extend(c - Eigen::Vector2d::Constant(r));
      out.extend(c + Eigen::Vector2d::Constant(r));
      continue;
    }
    for (const auto& e : link.collisions) {
      const Geometry& g = e.geometry;
      // The element's bounds in its own frame: centred for the primitives, the file's for a mesh.
      Eigen::AlignedBox3d local(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
      if (g.kind == Geometry::Kind::kBox)
        local = Eigen::AlignedBox3d(-g.box_size / 2.0, g.box_size / 2.0);
      else if (g.kind == Geometry::Kind::kCylinder)
        local = Eigen::AlignedBox3d(-Eigen::Vector3d(g.radius_m, g.radius_m, g.length_m / 2.0),
                                    Eigen::Vector3d(g.radius_m, g.radius_m, g.length_m / 2.0));
      else if (g.kind == Geometry::Kind::kSphere)
        local = Eigen::AlignedBox3d(-Eigen::Vector3d::Constant(g.radius_m), Eigen::Vector3d::Constant(g.radius_m));
      else if (g.kind == Geometry::Kind::kMesh && g.mesh && !g.mesh->vertices.empty())
        local = g.mesh->bounds(g.mesh_scale);
      const Eigen::Isometry3d at = frame * e.origin;
      for (int i = 0; i < 8; ++i)
        out.extend((at * local.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i))).head<2>());
    }
  }
  return out;
}

bool convex_polygons_overlap(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  if (a.size() < 3 || b.size() < 3) return false;
  return !has_separating_edge(a, a, b) && !has_separating_edge(b, a, b);
}

}  // namespace trackbench
