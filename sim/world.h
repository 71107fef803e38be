// The Bullet world: a ground plane (level or tilted), static boxes on it and the robot as one
// btMultiBody, owned here and nowhere else. Only sim/world.cpp includes Bullet headers; callers see the project's value types.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "core/types.h"
#include "sim/ground.h"
#include "sim/robot_model.h"

namespace trackbench {

// Every contact, friction and solver setting that decides whether the robot drives the way its
// kinematics say. The reason for each default is given in sim/scenario_schema.cpp (the schema
// the loader and the docs share) and measured in docs/physics.md.
struct PhysicsSettings {
  double dt_s = 0.001;  // one physics step (control period / substeps)
  double gravity_mps2 = 9.81;
  int solver_iterations = 50;
  double ground_friction = 1.0;
  double wheel_friction = 1.0;
  double caster_friction = 0.0;
  double body_friction = 0.5;  // every other link (the chassis, should it touch the ground)
  bool wheel_sphere_collision = true;  // replace the wheel collision by a sphere of its radius
  // A mesh collision (other than a wheel's, fitted with a cylinder at load): its convex hull, or
  // the box of its axis-aligned bounds in the mesh's frame.
  enum class MeshCollision { kHull, kBox };
  MeshCollision mesh_collision = MeshCollision::kHull;
  // How the solver bounds a contact's friction force in its two tangent directions: kCone, Bullet's
  // multibody default, projects it onto the disc |f| <= mu N; kPyramid bounds each direction by
  // mu N (physics.friction_model, docs/physics.md "Skid steer": a skid steer turns about as
  // Coulomb's law says with the pyramid, 2.2 times too slowly with the cone).
  enum class Friction { kCone, kPyramid };
  Friction friction = Friction::kCone;
  double max_wheel_torque_Nm = 2.0;    // the joint velocity motor's torque limit
  // Ball casters get caster_friction (a free ball barely drags); a swivel caster's wheel rolls, so
  // it gets wheel_friction and, with wheel_sphere_collision, a sphere of its radius.
  std::vector<Caster> casters;
  Ground ground;  // the floor: level and empty unless `ground:` says otherwise
};

class World {
 public:
  // Places the robot with its axle midpoint (wheels.axle_midpoint) above `start` and its wheels on
  // the ground, at rest; on a slope tilted with the plane, its heading seen from above start.theta.
  World(const RobotModel& model, const WheelJoints& wheels, const PhysicsSettings& settings,
        const Pose2& start);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // A horizontal force on the chassis at its centre of mass, in the world frame [N], applied in
  // every following step until changed (a push, a tow, a slope's pull).
  void set_base_force(double fx_N, double fy_N);
  // Wheel speeds the joint velocity motors drive towards, within the torque limit [rad/s].
  void set_wheel_targets(const WheelSpeeds& target);
  // Advances exactly one physics step of settings.dt_s; returns Bullet's count of internal steps
  // (always 1: no interpolation, no catch-up; tests assert it).
  int step();

  double time_s() const { return time_s_; }
  // Planar pose of the axle midpoint, heading of the root link's x axis.
  Pose2 pose() const;
  // Height of the root frame above the ground and its roll and pitch [m, rad], for sanity checks.
  Eigen::Isometry3d root_transform() const;
  // Wheel speeds read back from the joints, positive forward [rad/s].
  WheelSpeeds wheel_speeds() const;
  // The torque each side's wheel motors applied in the last step [N m], positive forward: a
  // skid steer's side is the sum of its wheels'.
  WheelTorques wheel_torques() const;
  // The largest torque one wheel motor applied in the last step [N m] (each is limited to
  // max_wheel_torque_Nm).
  double largest_joint_torque() const;
  // World pose of every link frame (URDF frames, not centres of mass), in model link order.
  std::vector<Eigen::Isometry3d> link_poses() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double time_s_ = 0.0;
  double base_force_x_N_ = 0.0, base_force_y_N_ = 0.0;
};

}  // namespace trackbench
