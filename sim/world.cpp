#include "sim/world.h"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <BulletCollision/CollisionShapes/btShapeHull.h>

#include <algorithm>
#include <cmath>

#include "core/kinematics.h"

static_assert(sizeof(btScalar) == 8,
              "trackbench needs double-precision Bullet: link the -float64 libraries and define "
              "BT_USE_DOUBLE_PRECISION (CMake does both through pkg-config bullet-float64)");

namespace trackbench {

namespace {

btVector3 bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }

btTransform bt(const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond q(t.linear());
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), bt(Eigen::Vector3d(t.translation())));
}

Eigen::Isometry3d eigen(const btTransform& t) {
  const btQuaternion q = t.getRotation();
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).toRotationMatrix();
  const btVector3& p = t.getOrigin();
  out.translation() = Eigen::Vector3d(p.x(), p.y(), p.z());
  return out;
}

// btMultiBody wants each link's frame at its centre of mass with axes along the principal axes
// of inertia, and the inertia as a diagonal. Returns that frame (in the URDF link frame) and the
// diagonal. A tensor that is already diagonal keeps the link's own axes.
struct PrincipalInertia {
  Eigen::Isometry3d frame;  // COM principal frame in the link frame
  Eigen::Vector3d diagonal;
};
PrincipalInertia principal_inertia(const LinkModel& link) {
  PrincipalInertia out{link.inertial_origin, link.inertia.diagonal()};
  const Eigen::Matrix3d& I = link.inertia;
  const double off = std::abs(I(0, 1)) + std::abs(I(0, 2)) + std::abs(I(1, 2));
  if (off <= 1e-12 * I.trace()) return out;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
  Eigen::Matrix3d axes = eig.eigenvectors();
  if (axes.determinant() < 0) axes.col(2) = -axes.col(2);  // a rotation, not a reflection
  out.frame.linear() = link.inertial_origin.linear() * axes;
  out.diagonal = eig.eigenvalues();
  return out;
}

// A hull of more points than this is reduced by btShapeHull to about 42 of its support points
// (docs/physics.md): collision cost grows with the points, and a chassis needs no finer shape.
constexpr int kMaxHullPoints = 100;
// Bullet adds a convex hull's margin outside its points (0.04 m by default, which would lift a
// chassis hull by 4 cm); 1 mm keeps contacts stable and the shape where the mesh is.
constexpr double kHullMargin_m = 0.001;

// The convex hull of a mesh with its URDF scale applied, in the mesh's frame.
btConvexHullShape* mesh_hull(const Geometry& g) {
  auto hull = std::make_unique<btConvexHullShape>();
  for (const auto& v : g.mesh->vertices) hull->addPoint(bt(Eigen::Vector3d(v.cast<double>().cwiseProduct(g.mesh_scale))), false);
  if (hull->getNumPoints() > kMaxHullPoints) {
    hull->setMargin(0.0);  // btShapeHull samples the support points, margin included
    btShapeHull reduced(hull.get());
    reduced.buildHull(0.0);
    auto small = std::make_unique<btConvexHullShape>();
    for (int i = 0; i < reduced.numVertices(); ++i) small->addPoint(reduced.getVertexPointer()[i], false);
    hull = std::move(small);
  }
  // The margin first: the cached bounds include the margin they were computed with.
  hull->setMargin(kHullMargin_m);
  hull->recalcLocalAabb();
  return hull.release();
}

// The Bullet shape of a geometry and its centre in the element's frame (the origin but for the
// box of a mesh's bounds).
std::pair<btCollisionShape*, Eigen::Isometry3d> make_shape(const Geometry& g, PhysicsSettings::MeshCollision mesh_mode) {
  const Eigen::Isometry3d at_origin = Eigen::Isometry3d::Identity();
  switch (g.kind) {
    case Geometry::Kind::kBox: return {new btBoxShape(bt(Eigen::Vector3d(g.box_size / 2.0))), at_origin};
    // URDF cylinders lie along their local z.
    case Geometry::Kind::kCylinder:
      return {new btCylinderShapeZ(btVector3(g.radius_m, g.radius_m, g.length_m / 2.0)), at_origin};
    case Geometry::Kind::kSphere: return {new btSphereShape(g.radius_m), at_origin};
    case Geometry::Kind::kMesh: {
      if (mesh_mode == PhysicsSettings::MeshCollision::kHull) return {mesh_hull(g), at_origin};
      const Eigen::AlignedBox3d bounds = g.mesh->bounds(g.mesh_scale);
      Eigen::Isometry3d centre = Eigen::Isometry3d::Identity();
      centre.translation() = bounds.center();
      // A flat mesh (a plate of zero thickness) still gets a box Bullet can collide with.
      return {new btBoxShape(bt(Eigen::Vector3d(bounds.sizes().cwiseMax(2e-3) / 2.0))), centre};
    }
  }
  return {nullptr, at_origin};
}

}  // namespace

struct World::Impl {
  // Bullet's world pieces, declared in construction order; ~Impl removes and frees in reverse.
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;

  std::unique_ptr<btCollisionShape> ground_shape;
  std::unique_ptr<btRigidBody> ground;
  std::vector<std::unique_ptr<btCollisionShape>> box_shapes;  // ground.boxes, static
  std::vector<std::unique_ptr<btRigidBody>> boxes;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;  // children of the compounds too
  std::unique_ptr<btMultiBody> body;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::unique_ptr<btMultiBodyJointMotor> left_motor, right_motor;
  // A skid steer's coupled wheels (WheelJoints): each side's take that side's target.
  std::vector<std::unique_ptr<btMultiBodyJointMotor>> left_coupled_motors, right_coupled_motors;

  std::vector<Eigen::Isometry3d> com_to_link;  // inverse of each link's principal frame
  WheelJoints wheels;
  PhysicsSettings settings;

  // The plane, level (the z = 0 plane of old, built as before so a level run keeps its bits) or
  // tilted about a line through the origin, and the boxes resting on it: static bodies with the
  // ground's friction (a box may have its own) and no restitution, rolling or spinning friction.
  // Bullet multiplies the two bodies' friction coefficients.
  void add_ground() {
    const Ground& g = settings.ground;
    ground_shape = g.level() ? std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0)
                             : std::make_unique<btStaticPlaneShape>(bt(g.normal()), 0);
    ground = std::make_unique<btRigidBody>(0.0, nullptr, ground_shape.get());
    ground->setFriction(settings.ground_friction);
    ground->setRollingFriction(0.0);
    ground->setSpinningFriction(0.0);
    ground->setRestitution(0.0);
    world->addRigidBody(ground.get());
    for (const GroundBox& box : g.boxes) {
      box_shapes.push_back(std::make_unique<btBoxShape>(bt(Eigen::Vector3d(box.size_m / 2.0))));
      btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, box_shapes.back().get());
      info.m_startWorldTransform = bt(g.box_pose(box));
      boxes.push_back(std::make_unique<btRigidBody>(info));
      btRigidBody& box_body = *boxes.back();
      box_body.setFriction(box.friction >= 0.0 ? box.friction : settings.ground_friction);
      box_body.setRollingFriction(0.0);
      box_body.setSpinningFriction(0.0);
      box_body.setRestitution(0.0);
      world->addRigidBody(&box_body);
    }
  }

  ~Impl() {
    if (!world) return;
    for (auto& c : right_coupled_motors) world->removeMultiBodyConstraint(c.get());
    for (auto& c : left_coupled_motors) world->removeMultiBodyConstraint(c.get());
    world->removeMultiBodyConstraint(left_motor.get());
    world->removeMultiBodyConstraint(right_motor.get());
    for (auto& c : colliders) world->removeCollisionObject(c.get());
    world->removeMultiBody(body.get());
    for (auto& b : boxes) world->removeRigidBody(b.get());
    world->removeRigidBody(ground.get());
  }
};

World::World(const RobotModel& model, const WheelJoints& wheels, const PhysicsSettings& settings,
             const Pose2& start)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.wheels = wheels;
  m.settings = settings;
  m.world = std::make_unique<btMultiBodyDynamicsWorld>(&m.dispatcher, &m.broadphase, &m.solver, &m.collision_config);
  m.world->setGravity(btVector3(0, 0, -settings.gravity_mps2));
  // 50 iterations: with 10 the two wheels run 0.1-0.2 % fast and unevenly, a slow heading drift
  // (toolchain-notes); 50 removes it at half the speed (docs/physics.md).
  m.world->getSolverInfo().m_numIterations = settings.solver_iterations;
  if (settings.friction == PhysicsSettings::Friction::kPyramid)
    m.world->getSolverInfo().m_solverMode |= SOLVER_DISABLE_IMPLICIT_CONE_FRICTION;

  m.add_ground();

  const int n_links = static_cast<int>(model.links.size()) - 1;  // the root is the base
  std::vector<PrincipalInertia> inertia;
  for (const auto& link : model.links) inertia.push_back(principal_inertia(link));
  for (const auto& pi : inertia) m.com_to_link.push_back(pi.frame.inverse());

  m.body = std::make_unique<btMultiBody>(n_links, model.links[0].mass_kg, bt(inertia[0].diagonal),
                                         /*fixedBase=*/false, /*canSleep=*/false);
  // Bullet's default damping (0.04) slows a coasting robot; real losses belong in the motor model.
  m.body->setLinearDamping(0.0);
  m.body->setAngularDamping(0.0);
  m.body->setHasSelfCollision(false);

  for (int li = 1; li <= n_links; ++li) {
    const LinkModel& link = model.links[li];
    const JointModel& joint = model.joints[link.parent_joint];
    const int parent = joint.parent_link;
    // The joint frame seen from the parent's COM frame, and this link's frame from its own COM
    // frame: the offsets and rotation btMultiBody expects (same construction as Bullet's own
    // URDF importer, which Debian does not ship).
    const btTransform in_parent = bt(Eigen::Isometry3d(m.com_to_link[parent] * joint.origin));
    const btTransform in_child = bt(m.com_to_link[li]);
    const btQuaternion rot_parent_to_this = in_child.getRotation() * in_parent.inverse().getRotation();
    const btVector3 axis = quatRotate(in_child.getRotation(), bt(joint.axis));
    const btVector3 mass_inertia = bt(inertia[li].diagonal);
    switch (joint.kind) {
      case JointModel::Kind::kFixed:
        m.body->setupFixed(li - 1, link.mass_kg, mass_inertia, parent - 1, rot_parent_to_this, in_parent.getOrigin(),
                           -in_child.getOrigin());
        break;
      case JointModel::Kind::kRevolute:
      case JointModel::Kind::kContinuous:
        m.body->setupRevolute(li - 1, link.mass_kg, mass_inertia, parent - 1, rot_parent_to_this, axis,
                              in_parent.getOrigin(), -in_child.getOrigin(), true);
        break;
      case JointModel::Kind::kPrismatic:
        m.body->setupPrismatic(li - 1, link.mass_kg, mass_inertia, parent - 1, rot_parent_to_this, axis,
                               in_parent.getOrigin(), -in_child.getOrigin(), true);
        break;
    }
  }
  m.body->finalizeMultiDof();

  // Start on the ground: the wheel centres one radius above it (each wheel's own radius: the
  // plant's wheels may differ from the URDF's, with their joints moved to keep the chassis level).
  const JointModel& left_joint = model.joints[wheels.left_joint];
  const Eigen::Vector3d wheel_centre = left_joint.origin.translation();
  const double root_height = round_collision_radius(model.links[left_joint.child_link]) - wheel_centre.z();
  Eigen::Isometry3d root = Eigen::Isometry3d::Identity();
  if (settings.ground.level()) {
    root.translation() = Eigen::Vector3d(start.x, start.y, root_height);
    root.linear() = Eigen::AngleAxisd(start.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  } else {
    // Tilted with the plane, the root `root_height` from it along its normal, and right
    // above (start.x, start.y), so the planar pose the controller sees at t = 0 is `start`: the
    // root's distance to the plane n . p = cos(a) z - sin(a) (d . xy) is that height when
    // z = h(x, y) + height / cos(a).
    root = settings.ground.surface_frame(start.x, start.y, start.theta);
    root.translation().z() += root_height / std::cos(settings.ground.slope_rad);
  }
  // Then back from the axle midpoint to the root frame, along the root's own x-y (parallel to the
  // ground, so the height above it stays).
  root.translation() -= root.linear() * Eigen::Vector3d(wheels.axle_midpoint.x(), wheels.axle_midpoint.y(), 0.0);
  m.body->setBaseWorldTransform(bt(Eigen::Isometry3d(root * inertia[0].frame)));
  m.world->addMultiBody(m.body.get());

  // Collision shapes, one compound per link in its COM frame.
  const int left_wheel_link = model.joints[wheels.left_joint].child_link;
  const int right_wheel_link = model.joints[wheels.right_joint].child_link;
  std::vector<int> wheel_links;
  for (int j : wheels.driven_joints()) wheel_links.push_back(model.joints[j].child_link);
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_v;
  m.body->forwardKinematics(scratch_q, scratch_v);
  for (int li = 0; li <= n_links; ++li) {
    const LinkModel& link = model.links[li];
    const bool is_wheel = std::find(wheel_links.begin(), wheel_links.end(), li) != wheel_links.end();
    const auto caster = std::find_if(settings.casters.begin(), settings.casters.end(),
                                     [li](const Caster& c) { return c.link == li; });
    const bool is_ball_caster = caster != settings.casters.end() &&
                                (caster->kind == Caster::Kind::kBall || caster->kind == Caster::Kind::kSlide);
    const bool is_swivel_wheel = caster != settings.casters.end() && caster->kind == Caster::Kind::kSwivel;
    std::vector<CollisionElement> elements = link.collisions;
    if ((is_wheel || is_swivel_wheel) && settings.wheel_sphere_collision) {
      // A cylinder on a plane touches at one point of one rim edge chosen by round-off, so the
      // contact wanders across the tyre width and the spin centre wobbles by centimetres
      // (toolchain-notes, docs/physics.md). A sphere of the wheel radius touches exactly below
      // the wheel centre, where the kinematics assume the contact is.
      CollisionElement sphere;
      sphere.geometry.kind = Geometry::Kind::kSphere;
      sphere.geometry.radius_m = round_collision_radius(link);
      elements = {sphere};
    }
    if (elements.empty()) continue;
    auto compound = std::make_unique<btCompoundShape>();
    for (const auto& e : elements) {
      const auto [shape, centre] = make_shape(e.geometry, settings.mesh_collision);
      m.shapes.emplace_back(shape);
      compound->addChildShape(bt(Eigen::Isometry3d(m.com_to_link[li] * e.origin * centre)), m.shapes.back().get());
    }
    auto collider = std::make_unique<btMultiBodyLinkCollider>(m.body.get(), li - 1);
    collider->setCollisionShape(compound.get());
    m.shapes.push_back(std::move(compound));
    double friction = settings.body_friction;
    if (is_wheel || is_swivel_wheel) friction = settings.wheel_friction;
    if (is_ball_caster) friction = settings.caster_friction;
    collider->setFriction(friction);
    // Rolling and spinning friction stay 0: rolling resistance belongs in the motor model.
    collider->setRollingFriction(0.0);
    collider->setSpinningFriction(0.0);
    collider->setRestitution(0.0);
    const btTransform world_tf =
        li == 0 ? m.body->getBaseWorldTransform() : m.body->getLink(li - 1).m_cachedWorldTransform;
    collider->setWorldTransform(world_tf);
    m.world->addCollisionObject(collider.get(), btBroadphaseProxy::DefaultFilter, btBroadphaseProxy::AllFilter);
    if (li == 0)
      m.body->setBaseCollider(collider.get());
    else
      m.body->getLink(li - 1).m_collider = collider.get();
    m.colliders.push_back(std::move(collider));
  }
  m.body->updateCollisionObjectWorldTransforms(scratch_q, scratch_v);

  // Joint velocity motors on the wheels. Their impulse limit is per step: torque * dt.
  const double max_impulse = settings.max_wheel_torque_Nm * settings.dt_s;
  m.left_motor = std::make_unique<btMultiBodyJointMotor>(m.body.get(), left_wheel_link - 1, 0.0, max_impulse);
  m.right_motor = std::make_unique<btMultiBodyJointMotor>(m.body.get(), right_wheel_link - 1, 0.0, max_impulse);
  m.world->addMultiBodyConstraint(m.left_motor.get());
  m.world->addMultiBodyConstraint(m.right_motor.get());
  for (const auto& c : wheels.left_coupled) {
    m.left_coupled_motors.push_back(
        std::make_unique<btMultiBodyJointMotor>(m.body.get(), model.joints[c.joint].child_link - 1, 0.0, max_impulse));
    m.world->addMultiBodyConstraint(m.left_coupled_motors.back().get());
  }
  for (const auto& c : wheels.right_coupled) {
    m.right_coupled_motors.push_back(
        std::make_unique<btMultiBodyJointMotor>(m.body.get(), model.joints[c.joint].child_link - 1, 0.0, max_impulse));
    m.world->addMultiBodyConstraint(m.right_coupled_motors.back().get());
  }
}

World::~World() = default;

void World::set_wheel_targets(const WheelSpeeds& target) {
  Impl& m = *impl_;
  m.left_motor->setVelocityTarget(m.wheels.left_sign * target.left);
  m.right_motor->setVelocityTarget(m.wheels.right_sign * target.right);
  for (std::size_t i = 0; i < m.left_coupled_motors.size(); ++i)
    m.left_coupled_motors[i]->setVelocityTarget(m.wheels.left_coupled[i].sign * target.left);
  for (std::size_t i = 0; i < m.right_coupled_motors.size(); ++i)
    m.right_coupled_motors[i]->setVelocityTarget(m.wheels.right_coupled[i].sign * target.right);
}

void World::set_base_force(double fx_N, double fy_N) {
  base_force_x_N_ = fx_N;
  base_force_y_N_ = fy_N;
}

int World::step() {
  // Bullet clears external forces after every step, so a standing force is applied anew.
  if (base_force_x_N_ != 0.0 || base_force_y_N_ != 0.0)
    impl_->body->addBaseForce(btVector3(base_force_x_N_, base_force_y_N_, 0.0));
  // maxSubSteps = 0: exactly one internal step of dt, no fixed-step interpolation or catch-up.
  const int internal = impl_->world->stepSimulation(impl_->settings.dt_s, 0);
  time_s_ += impl_->settings.dt_s;
  return internal;
}

Eigen::Isometry3d World::root_transform() const {
  return eigen(impl_->body->getBaseWorldTransform()) * impl_->com_to_link[0];
}

Pose2 World::pose() const {
  const Eigen::Isometry3d root = root_transform();
  const Eigen::Matrix3d& R = root.linear();
  const Eigen::Vector3d axle =
      root * Eigen::Vector3d(impl_->wheels.axle_midpoint.x(), impl_->wheels.axle_midpoint.y(), 0.0);
  return Pose2{axle.x(), axle.y(), std::atan2(R(1, 0), R(0, 0))};
}

WheelSpeeds World::wheel_speeds() const {
  const Impl& m = *impl_;
  const int l = m.left_motor->getLinkA(), r = m.right_motor->getLinkA();
  return WheelSpeeds{m.wheels.left_sign * m.body->getJointVel(l), m.wheels.right_sign * m.body->getJointVel(r)};
}

WheelTorques World::wheel_torques() const {
  const Impl& m = *impl_;
  WheelTorques t{m.wheels.left_sign * m.left_motor->getAppliedImpulse(0) / m.settings.dt_s,
                 m.wheels.right_sign * m.right_motor->getAppliedImpulse(0) / m.settings.dt_s};
  for (std::size_t i = 0; i < m.left_coupled_motors.size(); ++i)
    t.left += m.wheels.left_coupled[i].sign * m.left_coupled_motors[i]->getAppliedImpulse(0) / m.settings.dt_s;
  for (std::size_t i = 0; i < m.right_coupled_motors.size(); ++i)
    t.right += m.wheels.right_coupled[i].sign * m.right_coupled_motors[i]->getAppliedImpulse(0) / m.settings.dt_s;
  return t;
}

double World::largest_joint_torque() const {
  const Impl& m = *impl_;
  double largest = std::max(std::abs(m.left_motor->getAppliedImpulse(0)), std::abs(m.right_motor->getAppliedImpulse(0)));
  for (const auto& c : m.left_coupled_motors) largest = std::max(largest, std::abs(c->getAppliedImpulse(0)));
  for (const auto& c : m.right_coupled_motors) largest = std::max(largest, std::abs(c->getAppliedImpulse(0)));
  return largest / m.settings.dt_s;
}

std::vector<Eigen::Isometry3d> World::link_poses() const {
  const Impl& m = *impl_;
  std::vector<Eigen::Isometry3d> poses;
  poses.reserve(m.com_to_link.size());
  poses.push_back(root_transform());
  for (int i = 0; i < m.body->getNumLinks(); ++i) {
    // The collider follows the link's COM frame; Bullet refreshes it at the end of every step.
    const btCollisionObject* collider = m.body->getLink(i).m_collider;
    if (collider != nullptr) {
      poses.push_back(eigen(collider->getWorldTransform()) * m.com_to_link[i + 1]);
    } else {
      // No collision geometry: compose the link's COM frame from the base outwards.
      btTransform com = m.body->getBaseWorldTransform();
      std::vector<int> chain;
      for (int j = i; j >= 0; j = m.body->getParent(j)) chain.push_back(j);
      for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
        const btMultibodyLink& link = m.body->getLink(*it);
        // m_cachedRVector: parent COM to this COM in this frame; m_cachedRotParentToThis.
        const btQuaternion rot_this_to_parent = link.m_cachedRotParentToThis.inverse();
        com = com * btTransform(rot_this_to_parent, quatRotate(rot_this_to_parent, link.m_cachedRVector));
      }
      poses.push_back(eigen(com) * m.com_to_link[i + 1]);
    }
  }
  return poses;
}

}  // namespace trackbench
