// Fixed joints and massless links lumped as Gazebo's URDF conversion does (docs/physics.md,
// "Published descriptions"): published descriptions hang base_link from a massless
// base_footprint (REP-120) by a fixed joint, and sensor links (imu, lidar, camera) from base_link
// by fixed joints, often with no <inertial>. A rigid body made of several URDF links is one
// Bullet link; the lumped parts keep their collisions and visuals in their own frames.
#pragma once

#include <string>
#include <vector>

#include "sim/robot_model.h"

namespace trackbench {

// `model` with every link on a fixed joint merged into its parent, repeatedly, so that what is
// left are the root and the links on moving joints. A merged link's mass and inertia are combined
// with its parent's about their common centre of mass (parallel-axis theorem); its collisions and
// visuals move into the parent's frame; its child joints start from the parent. A link none was
// merged into (with mass) keeps its inertial bit for bit.
//
// Kept as their own link, on their fixed joint: parts with a mass and a collision of their own
// whose parent holds a mass already (a caster or skid: Bullet gives friction per link, and a
// caster's contact takes the caster friction). Merged: massless parts, parts without collision,
// and every part of a massless parent (the massless base_footprint takes base_link's mass).
//
// What was merged is listed in the result's `lumped`, in tree order.
// Throws ConfigError "FILE:LINE: link 'NAME': ..." for a massless link left on a moving joint (it
// would move with no inertia), and for a root with no mass once everything is lumped.
RobotModel lump_fixed_links(const RobotModel& model);

// A part counts as touching the ground when its lowest point comes within this of the plane under
// the wheels, or below it (a caster set a few millimetres low tilts the chassis, as on the real
// robot).
inline constexpr double kTouchesGround_m = 0.005;

// The lowest point of a collision element of a link, in the root frame at rest (every joint at
// zero): what decides whether a part touches the ground.
double lowest_point_z(const RobotModel& model, int link, const CollisionElement& element);

// The ground plane's height in the root frame at rest: the bottom of the wheels (the rotary
// joints about the root's lateral axis whose link has a round or mesh collision). NaN when no
// link looks like a wheel.
double ground_height_at_rest(const RobotModel& model);

}  // namespace trackbench
