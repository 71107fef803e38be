#include "sim/bullet_plant.h"

#include "sim/wheel_motors.h"

#include <algorithm>
#include <cmath>

namespace trackbench {

BulletPlant::BulletPlant(const Scenario& scenario)
    : world_(plant_robot(scenario), plant_wheels(scenario), scenario.physics, scenario.initial_pose),
      left_motor_(plant_left_motor(scenario)),
      right_motor_(plant_right_motor(scenario)),
      push_(scenario.push),
      substeps_(scenario.substeps),
      max_torque_Nm_(scenario.physics.max_wheel_torque_Nm) {}

PlantMeasurement BulletPlant::measure() {
  // Read back from the physics: a slipping or blocked wheel shows up here.
  PlantMeasurement m;
  m.pose = world_.pose();
  m.wheel_speeds = world_.wheel_speeds();
  return m;
}

PlantReport BulletPlant::advance(const MotorInputs& u, const WheelSpeeds& desired) {
  return advance_pieces({InputPiece{left_motor_.params().Ts_s, u}}, desired);
}

PlantReport BulletPlant::advance_pieces(const std::vector<InputPiece>& pieces, const WheelSpeeds&) {
  // The motor models: the speed each motor makes over this period, from y(k) to y(k+1).
  const PeriodSpeeds speeds = advance_wheel_motors(left_motor_, right_motor_, pieces);
  const double left_from = speeds.from.left, right_from = speeds.from.right;
  const double left_to = speeds.to.left, right_to = speeds.to.right;

  // The joint velocity motors follow the motor model's speed, interpolated linearly across the
  // period (the model's output is known only at the samples), within the torque limit: the motor
  // model says how fast the motor would turn, Bullet what the wheel really does against the
  // robot's inertia and the ground.
  double max_torque = 0.0;
  for (int j = 1; j <= substeps_; ++j) {
    const double blend = static_cast<double>(j) / substeps_;
    const double t = world_.time_s();
    const bool pushed = push_.duration_s > 0.0 && t >= push_.start_s && t < push_.start_s + push_.duration_s;
    world_.set_base_force(pushed ? push_.fx_N : 0.0, pushed ? push_.fy_N : 0.0);
    world_.set_wheel_targets({left_from + blend * (left_to - left_from), right_from + blend * (right_to - right_from)});
    world_.step();
    max_torque = std::max(max_torque, world_.largest_joint_torque());
  }
  physics_steps_ += substeps_;
  PlantReport report;
  report.torque = world_.wheel_torques();
  report.torque_limited = max_torque >= 0.999 * max_torque_Nm_;
  return report;
}

}  // namespace trackbench
