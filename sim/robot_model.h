// The robot as described by its URDF, as plain values: links with their inertial, collision and
// visual elements, joints with origins and axes. Parsed once with urdfdom, immutable afterwards;
// sim/world.cpp turns it into a Bullet btMultiBody.
#pragma once

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/triangle_mesh.h"
#include "core/types.h"
#include "sim/package_path.h"

namespace trackbench {

struct Geometry {
  enum class Kind { kBox, kCylinder, kSphere, kMesh };
  Kind kind = Kind::kBox;
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();  // full extents [m], kBox
  double radius_m = 0.0;                               // kCylinder, kSphere
  double length_m = 0.0;                               // kCylinder, along its local z (URDF)
  // kMesh: the <mesh filename> as written, the file it resolved to, the <mesh scale> (each
  // factor finite and non-zero; a negative one mirrors) and the file's triangles, unscaled.
  std::string mesh_uri;
  std::string mesh_path;
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();
  std::shared_ptr<const TriangleMesh> mesh;
};

struct CollisionElement {
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // in the link frame
  Geometry geometry;
  // A wheel's mesh collision becomes a cylinder fitted to the mesh about the joint axis (a hull
  // would roll bumpily, and the kinematics need a radius): the mesh file it was fitted to, else
  // empty.
  std::string fitted_from_mesh;
};

struct VisualElement {
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // in the link frame
  Geometry geometry;
  // The URDF <material> colour; without one, a mesh file's own diffuse colour; else this grey.
  Eigen::Vector4f rgba{0.7f, 0.7f, 0.7f, 1.0f};
};

struct LinkModel {
  std::string name;
  double mass_kg = 0.0;  // 0 for a link with no <inertial> (massless), as the ROS tools read it
  Eigen::Isometry3d inertial_origin = Eigen::Isometry3d::Identity();  // COM frame in link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // [kg m^2] about the COM, inertial axes
  std::vector<CollisionElement> collisions;
  std::vector<VisualElement> visuals;
  int parent_joint = -1;  // index into RobotModel::joints, -1 for the root
  int source_line = 0;    // line of its <link> in the URDF, for messages (0: not from a file)
};

struct JointModel {
  enum class Kind { kFixed, kRevolute, kContinuous, kPrismatic };
  std::string name;
  Kind kind = Kind::kFixed;
  int parent_link = -1;
  int child_link = -1;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // child frame in the parent frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();           // in the joint (= child) frame
  double lower = 0.0, upper = 0.0;                           // [rad] or [m], kRevolute/kPrismatic
  double effort_limit = 0.0;                                 // [N m] or [N], 0 if not given
  double velocity_limit = 0.0;                               // [rad/s] or [m/s], 0 if not given
  int source_line = 0;  // line of its <joint> in the URDF, for messages (0: not from a file)
};

// A URDF link that is part of another in the model (sim/urdf_lumping.h).
struct LumpedLink {
  std::string link;   // the URDF link lumped
  std::string into;   // the link it became part of
  std::string joint;  // the fixed joint to its parent
  bool massless = false;  // it had no <inertial>
};

inline bool is_rotary(const JointModel& j) {
  return j.kind == JointModel::Kind::kRevolute || j.kind == JointModel::Kind::kContinuous;
}

// Links in tree order: the root first, every parent before its children.
struct RobotModel {
  std::string name;
  std::string source_path;
  std::vector<LinkModel> links;
  std::vector<JointModel> joints;
  std::vector<LumpedLink> lumped;  // what load_urdf merged, in the file's tree order

  int find_link(const std::string& name) const;
  int find_joint(const std::string& name) const;
  double total_mass_kg() const;
};

// Parses a URDF file and reads the mesh files it names (sim/mesh_file.h: STL, OBJ, COLLADA;
// package:// URIs found through `packages`, sim/package_path.h). Throws ConfigError with a
// one-line message "FILE:LINE: link 'NAME': what" (the line of the element at fault, from
// TinyXML; urdfdom keeps none) for: a missing, unreadable or too large file (kMaxUrdfFileBytes),
// a xacro file, malformed XML, a URDF urdfdom refuses, a mass or inertia that is not a finite
// number (the text found is quoted) or a mass <= 0, a non-positive-definite inertia, a
// floating or planar joint, a massless link on a moving joint, a tree deeper than kMaxUrdfDepth links or with more than
// kMaxUrdfLinks links; and for a mesh ("FILE:LINE: link 'NAME' visual 0: mesh 'URI': what") whose
// URI does not resolve, whose file is missing, unreadable, too large, not a mesh assimp reads,
// without triangles or with too many (kMaxMeshTriangles, kMaxRobotMeshTriangles), or whose scale
// has a zero factor.
// Links on fixed joints and links without <inertial> are then lumped into their parents as
// Gazebo does (sim/urdf_lumping.h; RobotModel::lumped lists them). A mesh collision of a link
// that can be a wheel (its joint continuous or revolute, from the root, about the root's y axis)
// is replaced by a cylinder fitted to it (fitted_from_mesh).
inline constexpr int kMaxUrdfDepth = 64;
inline constexpr int kMaxUrdfLinks = 1000;
inline constexpr std::uintmax_t kMaxUrdfFileBytes = 4 * 1024 * 1024;
RobotModel load_urdf(const std::string& path, const PackagePath& packages = {});

// The cylinder about `axis` (a unit vector in the link frame, through the link origin's
// direction) that bounds a mesh collision: length the mesh's extent along the axis, radius half
// its larger extent across it, centred on the mesh's bounds. Its origin puts the cylinder's z
// along the axis.
CollisionElement fitted_cylinder(const CollisionElement& mesh_collision, const Eigen::Vector3d& axis);

// The wheel geometry the kinematics need, from the two wheel joints: the radius of the wheel
// link's collision cylinder or sphere, and half the distance between the joint origins.
// A skid steer (two or three wheels a side: Jackal, Husky, lab builds) names its other driven
// wheels too, the coupled joints of each side: they take their side's command. Its geometry is
// then the wheels' centre (axle_midpoint: the mean of every driven wheel's joint origin, the
// point a symmetric skid steer turns about) and half the distance between the sides' mean y.
// Throws ConfigError naming the joint when a joint is missing or named twice, is not revolute or
// continuous, does not hang from the root, has an axis that is not the lateral (y) axis of the
// root, its wheel has no round collision or a radius other than the side's first wheel's, or it
// is on the wrong side.
struct WheelJoints {
  int left_joint = -1, right_joint = -1;
  // +1 when the joint axis is +y of the root (positive joint speed drives forward), -1 for -y.
  double left_sign = 1.0, right_sign = 1.0;
  DiffDriveGeometry geometry;
  // The point the kinematics describe, in the root frame's x-y: the midpoint of the two wheel
  // joints' origins. The robot's pose is this point's (a URDF's root frame need not be on the axle).
  Eigen::Vector2d axle_midpoint = Eigen::Vector2d::Zero();
  // A skid steer's other driven wheels, each with its sign as above; empty for a differential drive.
  struct Coupled {
    int joint = -1;
    double sign = 1.0;
  };
  std::vector<Coupled> left_coupled, right_coupled;
  bool skid_steer() const { return !left_coupled.empty() || !right_coupled.empty(); }
  // Every driven wheel joint: left, right, then the coupled ones of each side.
  std::vector<int> driven_joints() const;
};
WheelJoints find_wheels(const RobotModel& model, const std::string& left_joint, const std::string& right_joint,
                        const std::vector<std::string>& left_coupled = {},
                        const std::vector<std::string>& right_coupled = {});

// The wheel joints of a URDF whose scenario does not name them: the continuous or revolute joints
// from the root link about the root's lateral (y) axis whose child link has a round (cylinder or
// sphere) collision. Two on opposite sides are a differential drive's wheels: {left (+y), right}
// (of three or more, the one pair on a common axle with no third wheel on it). Four or six of the
// same radius, half on each side, are a skid steer: each side's front wheel is its wheel, the
// others (front to back) its coupled ones. Throws ConfigError saying what was found (none, one,
// or which others) otherwise.
struct DetectedWheels {
  std::string left, right;
  std::vector<std::string> left_coupled, right_coupled;
};
DetectedWheels detect_wheel_joints(const RobotModel& model);

// A caster: a link besides the root and the wheels that carries the chassis on the ground.
// - kBall: a link with a sphere collision (a ball or a low-friction skid), any joint;
// - kSwivel: a wheel with a round collision on a continuous or revolute joint about a horizontal
//   axis, whose link hangs from a continuous or revolute joint about the root's vertical axis (the
//   swivel, with the wheel's axle off it so the wheel trails);
// - kSlide: any other link whose collision (box, cylinder or mesh) reaches the ground under the
//   wheels at rest: a low-friction sliding contact, as the real part (a nylon skid, a ball in a
//   box-shaped housing) is. Ball and sliding casters both take the caster friction. A round link
//   on a rotary joint that reaches the ground that way is a rolling wheel without a swivel (a
//   welded fork): kSwivel with swivel_joint -1, a wheel's friction.
struct Caster {
  enum class Kind { kBall, kSwivel, kSlide };
  Kind kind = Kind::kBall;
  int link = -1;          // the link that touches the ground
  int swivel_joint = -1;  // kSwivel: the vertical joint
};
// The casters of a URDF whose scenario does not name them: swivel casters first found by their
// joints, then ball casters (the other links with a sphere collision), then sliding ones (the
// other links whose collision reaches the ground at rest, sim/urdf_lumping.h). None, one or two;
// throws ConfigError naming them when there are more (name them with robot.caster_links).
std::vector<Caster> detect_casters(const RobotModel& model, const WheelJoints& wheels);
// The caster named `link_name`: a swivel caster when its joints say so (as above), a ball when
// it has a sphere collision, else a sliding contact. Throws ConfigError when there is no such link
// (or it was lumped into another: the message says which), it is the root or a wheel, or it has no
// collision.
Caster caster_named(const RobotModel& model, const WheelJoints& wheels, const std::string& link_name);

// The robot as it really is when it differs from its URDF (scenario `plant:`). Returns a copy of
// `model` where
// - each wheel link's round collision and visual elements have their radius scaled, and the
//   wheel joint is raised by the radius gained (lowered by the radius lost), so the chassis stays
//   level and at the URDF's height with the caster on the ground;
// - the two wheel joints are moved along the root's y about their midpoint by `track_scale`;
// - a point mass `payload_kg` at `payload_at` (root frame) is merged into the root link: total
//   mass, the mass-weighted centre of mass, and the inertia of both parts about the new centre of
//   mass by the parallel-axis theorem (a point mass has none of its own).
// A scale of exactly 1 and a payload of 0 leave those parts untouched, bit for bit.
struct PlantGeometryChange {
  double left_radius_scale = 1.0, right_radius_scale = 1.0;
  double track_scale = 1.0;
  double payload_kg = 0.0;
  Eigen::Vector3d payload_at = Eigen::Vector3d::Zero();
};
RobotModel changed_robot(const RobotModel& model, const WheelJoints& wheels, const PlantGeometryChange& change);

// A link's frame in the root frame with every joint at zero (the URDF's rest pose).
Eigen::Isometry3d link_at_rest(const RobotModel& model, int link);

// The radius of a link's round collision (the largest cylinder or sphere), 0 if it has none.
double round_collision_radius(const LinkModel& link);

}  // namespace trackbench
