#include "sim/robot_model.h"

#include <tinyxml.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <console_bridge/console.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "core/error.h"

namespace trackbench {

int RobotModel::find_link(const std::string& link_name) const {
  for (size_t i = 0; i < links.size(); ++i)
    if (links[i].name == link_name) return static_cast<int>(i);
  return -1;
}

int RobotModel::find_joint(const std::string& joint_name) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == joint_name) return static_cast<int>(i);
  return -1;
}

double RobotModel::total_mass_kg() const {
  double m = 0.0;
  for (const auto& l : links) m += l.mass_kg;
  return m;
}

namespace {

// urdfdom reports its reasons through console_bridge; keep the last error so the exception can
// carry it instead of a bare "failed to parse".
class CaptureErrors : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty()) first_error = text;
  }
  std::string first_error;
};

Eigen::Isometry3d to_eigen(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return t;
}

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw ConfigError(path + ": " + what);
}

Geometry to_geometry(const std::string& path, const std::string& where, const urdf::GeometrySharedPtr& g) {
  if (!g) fail(path, where + ": no geometry");
  Geometry out;
  switch (g->type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(*g);
      out.kind = Geometry::Kind::kBox;
      out.box_size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
      if (!(out.box_size.minCoeff() > 0.0)) fail(path, where + ": box size must be > 0");
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(*g);
      out.kind = Geometry::Kind::kCylinder;
      out.radius_m = c.radius;
      out.length_m = c.length;
      if (!(c.radius > 0.0 && c.length > 0.0)) fail(path, where + ": cylinder radius and length must be > 0");
      break;
    }
    case urdf::Geometry::SPHERE: {
      const auto& s = static_cast<const urdf::Sphere&>(*g);
      out.kind = Geometry::Kind::kSphere;
      out.radius_m = s.radius;
      if (!(s.radius > 0.0)) fail(path, where + ": sphere radius must be > 0");
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(*g);
      fail(path, where + ": mesh geometry ('" + m.filename +
                     "') is not supported; use box, cylinder or sphere");
    }
  }
  return out;
}

std::string read_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot be read");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

RobotModel load_urdf(const std::string& path) {
  const std::string xml = read_file(path);

  // TinyXML first: it knows the line of an XML syntax error, which urdfdom does not pass on.
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    fail(path + ":" + std::to_string(doc.ErrorRow()), std::string("malformed XML: ") + doc.ErrorDesc());
  }

  CaptureErrors capture;
  console_bridge::useOutputHandler(&capture);
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(xml);
  console_bridge::restorePreviousOutputHandler();
  if (!urdf) {
    fail(path, "not a valid URDF" + (capture.first_error.empty() ? std::string() : ": " + capture.first_error));
  }

  RobotModel model;
  model.name = urdf->getName();
  model.source_path = path;

  // Depth-first from the root so that every parent precedes its children (btMultiBody needs it).
  // The recursion is bounded: a wheeled robot is two or three links deep, and a chain of thousands
  // of links (a corrupt or hostile file) would overflow the stack.
  std::function<void(const urdf::LinkConstSharedPtr&, int, int)> visit = [&](const urdf::LinkConstSharedPtr& link,
                                                                               int parent_joint, int depth) {
    if (depth > kMaxUrdfDepth)
      fail(path, "link '" + link->name + "': the tree of links is deeper than " + std::to_string(kMaxUrdfDepth) +
                     " (a wheeled robot needs two or three levels)");
    if (model.links.size() >= static_cast<std::size_t>(kMaxUrdfLinks))
      fail(path, "more than " + std::to_string(kMaxUrdfLinks) + " links");
    LinkModel lm;
    lm.name = link->name;
    lm.parent_joint = parent_joint;
    const std::string where = "link '" + link->name + "'";
    if (!link->inertial) fail(path, where + ": no <inertial>; every link needs a mass > 0 and an inertia");
    const auto& in = *link->inertial;
    if (!(in.mass > 0.0) || !std::isfinite(in.mass))
      fail(path, where + ": mass must be > 0, got " + std::to_string(in.mass));
    lm.mass_kg = in.mass;
    lm.inertial_origin = to_eigen(in.origin);
    lm.inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(lm.inertia);
    if (!lm.inertia.allFinite() || eig.eigenvalues().minCoeff() <= 0.0)
      fail(path, where + ": inertia must be positive definite");
    for (size_t i = 0; i < link->collision_array.size(); ++i) {
      const auto& c = link->collision_array[i];
      lm.collisions.push_back(
          {to_eigen(c->origin), to_geometry(path, where + " collision " + std::to_string(i), c->geometry)});
    }
    for (size_t i = 0; i < link->visual_array.size(); ++i) {
      const auto& v = link->visual_array[i];
      VisualElement ve{to_eigen(v->origin), to_geometry(path, where + " visual " + std::to_string(i), v->geometry), {}};
      if (v->material) {
        const auto& c = v->material->color;
        ve.rgba = Eigen::Vector4f(c.r, c.g, c.b, c.a);
      }
      lm.visuals.push_back(ve);
    }
    const int link_index = static_cast<int>(model.links.size());
    model.links.push_back(std::move(lm));

    for (const auto& child : link->child_links) {
      const auto& j = *child->parent_joint;
      JointModel jm;
      jm.name = j.name;
      jm.parent_link = link_index;
      jm.origin = to_eigen(j.parent_to_joint_origin_transform);
      jm.axis = Eigen::Vector3d(j.axis.x, j.axis.y, j.axis.z);
      switch (j.type) {
        case urdf::Joint::FIXED: jm.kind = JointModel::Kind::kFixed; break;
        case urdf::Joint::REVOLUTE: jm.kind = JointModel::Kind::kRevolute; break;
        case urdf::Joint::CONTINUOUS: jm.kind = JointModel::Kind::kContinuous; break;
        case urdf::Joint::PRISMATIC: jm.kind = JointModel::Kind::kPrismatic; break;
        default: fail(path, "joint '" + j.name + "': only fixed, revolute, continuous and prismatic joints are supported");
      }
      if (jm.kind != JointModel::Kind::kFixed) {
        if (!(jm.axis.norm() > 0.0)) fail(path, "joint '" + j.name + "': axis must be non-zero");
        jm.axis.normalize();
      }
      if (j.limits) {
        jm.lower = j.limits->lower;
        jm.upper = j.limits->upper;
        jm.effort_limit = j.limits->effort;
        jm.velocity_limit = j.limits->velocity;
      }
      const int joint_index = static_cast<int>(model.joints.size());
      model.joints.push_back(jm);
      visit(child, joint_index, depth + 1);
    }
  };
  visit(urdf->getRoot(), -1, 0);
  // Child indices are known only once each child has been visited.
  for (size_t li = 0; li < model.links.size(); ++li)
    if (model.links[li].parent_joint >= 0) model.joints[model.links[li].parent_joint].child_link = static_cast<int>(li);
  return model;
}

WheelJoints find_wheels(const RobotModel& model, const std::string& left_joint, const std::string& right_joint) {
  WheelJoints w;
  const std::string& path = model.source_path;
  double wheel_radius[2] = {0.0, 0.0};
  Eigen::Vector3d centre[2];
  const std::string names[2] = {left_joint, right_joint};
  double signs[2] = {1.0, 1.0};
  for (int side = 0; side < 2; ++side) {
    const int j = model.find_joint(names[side]);
    if (j < 0) fail(path, "no joint named '" + names[side] + "' (robot.left_wheel_joint / robot.right_wheel_joint)");
    const JointModel& jm = model.joints[j];
    if (jm.kind != JointModel::Kind::kContinuous && jm.kind != JointModel::Kind::kRevolute)
      fail(path, "joint '" + jm.name + "': a wheel joint must be continuous or revolute");
    if (jm.parent_link != 0) fail(path, "joint '" + jm.name + "': a wheel must hang directly from the root link");
    const Eigen::Vector3d axis_in_root = jm.origin.linear() * jm.axis;
    if (std::abs(std::abs(axis_in_root.y()) - 1.0) > 1e-6)
      fail(path, "joint '" + jm.name + "': a wheel axis must be the root's lateral (y) axis");
    signs[side] = axis_in_root.y() > 0 ? 1.0 : -1.0;
    const LinkModel& wheel = model.links[jm.child_link];
    for (const auto& c : wheel.collisions) {
      if (c.geometry.kind == Geometry::Kind::kCylinder || c.geometry.kind == Geometry::Kind::kSphere)
        wheel_radius[side] = std::max(wheel_radius[side], c.geometry.radius_m);
    }
    if (!(wheel_radius[side] > 0.0))
      fail(path, "link '" + wheel.name + "': a wheel needs a cylinder or sphere collision");
    centre[side] = jm.origin.translation();
    (side == 0 ? w.left_joint : w.right_joint) = j;
  }
  if (std::abs(wheel_radius[0] - wheel_radius[1]) > 1e-9)
    fail(path, "the two wheels have different radii");
  if (!(centre[0].y() > centre[1].y()))
    fail(path, "joint '" + left_joint + "' is not on the left (+y) of '" + right_joint + "'");
  w.left_sign = signs[0];
  w.right_sign = signs[1];
  w.geometry.wheel_radius_m = wheel_radius[0];
  w.geometry.half_track_m = (centre[0] - centre[1]).norm() / 2.0;
  return w;
}

double round_collision_radius(const LinkModel& link) {
  double r = 0.0;
  for (const auto& c : link.collisions)
    if (c.geometry.kind == Geometry::Kind::kCylinder || c.geometry.kind == Geometry::Kind::kSphere)
      r = std::max(r, c.geometry.radius_m);
  return r;
}

RobotModel changed_robot(const RobotModel& model, const WheelJoints& wheels, const PlantGeometryChange& change) {
  RobotModel out = model;
  const auto scale_wheel = [&out](int joint, double scale) {
    if (scale == 1.0) return;
    JointModel& j = out.joints[joint];
    LinkModel& wheel = out.links[j.child_link];
    const double r = round_collision_radius(wheel);
    for (auto& c : wheel.collisions)
      if (c.geometry.kind == Geometry::Kind::kCylinder || c.geometry.kind == Geometry::Kind::kSphere)
        c.geometry.radius_m *= scale;
    for (auto& v : wheel.visuals)
      if (v.geometry.kind == Geometry::Kind::kCylinder || v.geometry.kind == Geometry::Kind::kSphere)
        v.geometry.radius_m *= scale;
    // Raised by what the radius gained: the wheel's bottom stays where it was under the chassis.
    j.origin.translation().z() += r * scale - r;
  };
  scale_wheel(wheels.left_joint, change.left_radius_scale);
  scale_wheel(wheels.right_joint, change.right_radius_scale);
  if (change.track_scale != 1.0) {
    auto left = out.joints[wheels.left_joint].origin.translation();
    auto right = out.joints[wheels.right_joint].origin.translation();
    const double mid = (left.y() + right.y()) / 2.0;
    left.y() = mid + change.track_scale * (left.y() - mid);
    right.y() = mid + change.track_scale * (right.y() - mid);
  }
  if (change.payload_kg > 0.0) {
    LinkModel& base = out.links[0];
    const double m0 = base.mass_kg, mp = change.payload_kg, m = m0 + mp;
    const Eigen::Vector3d c0 = base.inertial_origin.translation();
    const Eigen::Vector3d c = (m0 * c0 + mp * change.payload_at) / m;
    // Parallel axis: I_c = R I0 R^T + m0 (|d0|^2 E - d0 d0^T) + mp (|dp|^2 E - dp dp^T).
    const auto shift = [](double mass, const Eigen::Vector3d& d) {
      return Eigen::Matrix3d(mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
    };
    const Eigen::Matrix3d R = base.inertial_origin.linear();
    base.inertia = R * base.inertia * R.transpose() + shift(m0, c0 - c) + shift(mp, change.payload_at - c);
    base.inertia = (0.5 * (base.inertia + base.inertia.transpose())).eval();
    base.inertial_origin = Eigen::Isometry3d::Identity();
    base.inertial_origin.translation() = c;
    base.mass_kg = m;
  }
  return out;
}

}  // namespace trackbench
