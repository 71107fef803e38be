#include "sim/urdf_lumping.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace trackbench {

namespace {

std::string link_at(const RobotModel& model, const LinkModel& link) {
  return (link.source_line > 0 ? model.source_path + ":" + std::to_string(link.source_line) : model.source_path) +
         ": link '" + link.name + "'";
}

// How far a collision element reaches below its frame's origin along -z of the root, its frame
// given in the root frame.
double lowest_in(const Eigen::Isometry3d& frame, const Geometry& g) {
  const Eigen::Matrix3d& R = frame.linear();
  const double cz = frame.translation().z();
  switch (g.kind) {
    case Geometry::Kind::kBox: {
      const Eigen::Vector3d half = g.box_size / 2.0;
      return cz - (R.row(2).cwiseAbs().transpose().cwiseProduct(half)).sum();
    }
    case Geometry::Kind::kSphere: return cz - g.radius_m;
    case Geometry::Kind::kCylinder: {
      const double az = std::min(1.0, std::abs(R(2, 2)));  // the cylinder's axis, vertical part
      return cz - (az * g.length_m / 2.0 + g.radius_m * std::sqrt(std::max(0.0, 1.0 - az * az)));
    }
    case Geometry::Kind::kMesh: {
      double low = std::numeric_limits<double>::infinity();
      if (g.mesh)
        for (const auto& v : g.mesh->vertices)
          low = std::min(low, (frame * Eigen::Vector3d(v.cast<double>().cwiseProduct(g.mesh_scale))).z());
      return low;
    }
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace

double lowest_point_z(const RobotModel& model, int link, const CollisionElement& element) {
  return lowest_in(link_at_rest(model, link) * element.origin, element.geometry);
}

double ground_height_at_rest(const RobotModel& model) {
  double ground = std::numeric_limits<double>::quiet_NaN();
  for (const JointModel& j : model.joints) {
    if (!is_rotary(j) || j.child_link < 0) continue;
    const Eigen::Isometry3d at = link_at_rest(model, j.child_link);
    if (std::abs(std::abs((at.linear() * j.axis).y()) - 1.0) > 1e-6) continue;
    const LinkModel& wheel = model.links[j.child_link];
    double radius = round_collision_radius(wheel);
    for (const auto& c : wheel.collisions)
      if (c.geometry.kind == Geometry::Kind::kMesh && c.geometry.mesh)
        radius = std::max(radius, fitted_cylinder(c, j.axis).geometry.radius_m);
    if (!(radius > 0.0)) continue;
    const double bottom = at.translation().z() - radius;
    ground = std::isnan(ground) ? bottom : std::min(ground, bottom);
  }
  return ground;
}

RobotModel lump_fixed_links(const RobotModel& model) {
  const int n = static_cast<int>(model.links.size());
  // The mass each staying link holds so far (its own and what was merged into it, in tree order).
  std::vector<double> held(static_cast<std::size_t>(n), 0.0);

  // host[i]: the link i becomes part of (itself when it stays); in_host[i]: its frame there.
  std::vector<int> host(static_cast<std::size_t>(n), 0);
  std::vector<Eigen::Isometry3d> in_host(static_cast<std::size_t>(n), Eigen::Isometry3d::Identity());
  std::vector<int> index(static_cast<std::size_t>(n), -1);  // its index in the result, if it stays
  RobotModel out;
  out.name = model.name;
  out.source_path = model.source_path;
  for (int i = 0; i < n; ++i) {
    const LinkModel& link = model.links[static_cast<std::size_t>(i)];
    const JointModel* joint = link.parent_joint >= 0 ? &model.joints[static_cast<std::size_t>(link.parent_joint)] : nullptr;
    // On a fixed joint, a part with its own mass and shape stays a link when its parent holds a
    // mass already (a caster or skid keeps its own friction); a massless part, a part without
    // collision, or any part of a massless parent (base_link under base_footprint) is merged.
    bool stays = !joint || joint->kind != JointModel::Kind::kFixed;
    if (!stays)
      stays = link.mass_kg > 0.0 && !link.collisions.empty() &&
              held[static_cast<std::size_t>(host[static_cast<std::size_t>(joint->parent_link)])] > 0.0;
    if (stays) {
      host[static_cast<std::size_t>(i)] = i;
      held[static_cast<std::size_t>(i)] = link.mass_kg;
      index[static_cast<std::size_t>(i)] = static_cast<int>(out.links.size());
      LinkModel kept = link;
      kept.parent_joint = -1;
      if (joint) {
        // Its joint now starts from the link its parent became part of.
        const int parent = joint->parent_link;
        JointModel j = *joint;
        j.parent_link = index[static_cast<std::size_t>(host[static_cast<std::size_t>(parent)])];
        j.origin = in_host[static_cast<std::size_t>(parent)] * joint->origin;
        j.child_link = index[static_cast<std::size_t>(i)];
        kept.parent_joint = static_cast<int>(out.joints.size());
        out.joints.push_back(j);
      }
      out.links.push_back(std::move(kept));
      continue;
    }
    const int parent = joint->parent_link;
    const int into = host[static_cast<std::size_t>(parent)];
    host[static_cast<std::size_t>(i)] = into;
    held[static_cast<std::size_t>(into)] += link.mass_kg;
    in_host[static_cast<std::size_t>(i)] = in_host[static_cast<std::size_t>(parent)] * joint->origin;
    out.lumped.push_back({link.name, model.links[static_cast<std::size_t>(into)].name, joint->name, !(link.mass_kg > 0.0)});
  }

  // Mass, centre and inertia of each link that took others in, about the combined centre.
  for (int h = 0; h < n; ++h) {
    if (host[static_cast<std::size_t>(h)] != h) continue;
    LinkModel& target = out.links[static_cast<std::size_t>(index[static_cast<std::size_t>(h)])];
    double mass = 0.0;
    Eigen::Vector3d moment = Eigen::Vector3d::Zero();
    Eigen::Matrix3d about_origin = Eigen::Matrix3d::Zero();  // inertia about the host frame's origin
    bool took_mass = false;
    for (int i = 0; i < n; ++i) {
      if (host[static_cast<std::size_t>(i)] != h) continue;
      const LinkModel& part = model.links[static_cast<std::size_t>(i)];
      const Eigen::Isometry3d& tf = in_host[static_cast<std::size_t>(i)];
      if (i != h) {
        for (CollisionElement c : part.collisions) {
          c.origin = tf * c.origin;
          target.collisions.push_back(std::move(c));
        }
        for (VisualElement v : part.visuals) {
          v.origin = tf * v.origin;
          target.visuals.push_back(std::move(v));
        }
        took_mass = took_mass || part.mass_kg > 0.0;
      }
      if (!(part.mass_kg > 0.0)) continue;
      const Eigen::Isometry3d com = tf * part.inertial_origin;
      const Eigen::Vector3d c = com.translation();
      const Eigen::Matrix3d R = com.linear();
      about_origin += R * part.inertia * R.transpose() +
                      part.mass_kg * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
      mass += part.mass_kg;
      moment += part.mass_kg * c;
    }
    if (!took_mass) continue;  // nothing with mass joined it: its inertial stays as written
    const Eigen::Vector3d centre = moment / mass;
    target.mass_kg = mass;
    target.inertial_origin = Eigen::Isometry3d::Identity();
    target.inertial_origin.translation() = centre;
    target.inertia =
        about_origin - mass * (centre.squaredNorm() * Eigen::Matrix3d::Identity() - centre * centre.transpose());
    target.inertia = (target.inertia + target.inertia.transpose()) / 2.0;
  }

  for (const JointModel& j : out.joints) {
    const LinkModel& child = out.links[static_cast<std::size_t>(j.child_link)];
    if (!(child.mass_kg > 0.0))
      throw ConfigError(link_at(model, child) + ": no <inertial>, and joint '" + j.name +
                        "' moves it: a moving link needs a mass and an inertia (only links on fixed joints may "
                        "have none: they are lumped into their parent)");
  }
  if (!(out.links.front().mass_kg > 0.0))
    throw ConfigError(link_at(model, out.links.front()) +
                      ": no <inertial>, and no link with one is joined to it by a fixed joint: the robot's body "
                      "needs a mass");
  return out;
}

}  // namespace trackbench
