#include "sim/simulation.h"

#include <algorithm>
#include <stdexcept>

namespace trackbench {

namespace {

double clamp_abs(double v, double limit, bool& hit) {
  if (std::abs(v) > limit) hit = true;
  return std::clamp(v, -limit, limit);
}

}  // namespace

Simulation::Simulation(const Scenario& scenario)
    : scenario_(scenario),
      world_(std::make_unique<World>(scenario.robot, scenario.wheels, scenario.physics, scenario.initial_pose)),
      left_motor_(scenario.motor),
      right_motor_(scenario.motor) {
  trajectory_ = find_trajectory(scenario.reference.choice)->create(scenario.reference.params);
  const ControllerSetup setup{scenario.wheels.geometry, scenario.period_s};
  controller_ = find_controller(scenario.controller.choice)->create(scenario.controller.params, setup);
  const WheelLoopSetup loop_setup{scenario.motor, scenario.period_s};
  const WheelLoopEntry* loop = find_wheel_loop(scenario.inner_loop.choice);
  left_loop_ = loop->create(scenario.inner_loop.params, loop_setup);
  right_loop_ = loop->create(scenario.inner_loop.params, loop_setup);

  Observation first;
  first.pose = world_->pose();
  first.reference = trajectory_->sample(0.0);
  first.preview = trajectory_->sample(controller_->preview_horizon_s());
  controller_->reset(first);
  left_loop_->reset();
  right_loop_->reset();
}

TickRecord Simulation::tick() {
  if (done()) throw std::logic_error("Simulation::tick called after the last tick");
  TickRecord rec;
  rec.k = k_;
  rec.t = time_s();
  const DiffDriveGeometry& geometry = scenario_.wheels.geometry;

  // 1. Reference: where the robot should be now (and as far ahead as the controller asks).
  Observation obs;
  obs.t = rec.t;
  obs.reference = trajectory_->sample(rec.t);
  const double horizon = controller_->preview_horizon_s();
  obs.preview = horizon > 0.0 ? trajectory_->sample(rec.t + horizon) : obs.reference;

  // 2. Measurement, read back from the physics: a slipping or blocked wheel shows up here.
  obs.pose = world_->pose();
  obs.wheel_speeds = world_->wheel_speeds();

  // 3. Controller.
  const Command cmd = controller_->step(obs);

  // 4. Inverse kinematics (paper eqs 16, 17) and the wheel-speed clamp.
  WheelSpeeds desired = cmd.kind == Command::Kind::kTwist ? inverse_kinematics(geometry, cmd.twist) : cmd.wheels;
  desired.left = clamp_abs(desired.left, scenario_.max_wheel_speed_radps, rec.speed_limited);
  desired.right = clamp_abs(desired.right, scenario_.max_wheel_speed_radps, rec.speed_limited);
  rec.twist_cmd = forward_kinematics(geometry, desired);

  // 5. Inner wheel-speed loops: desired and measured speed -> motor input.
  const double u_left = left_loop_->step({desired.left, obs.wheel_speeds.left, left_motor_.state()});
  const double u_right = right_loop_->step({desired.right, obs.wheel_speeds.right, right_motor_.state()});

  // 6. Motor models: the speed each motor makes over this period, from y(k) to y(k+1).
  const double left_from = left_motor_.output(u_left), right_from = right_motor_.output(u_right);
  left_motor_.advance(u_left);
  right_motor_.advance(u_right);
  const double left_to = left_motor_.output(u_left), right_to = right_motor_.output(u_right);

  // 7. Physics substeps. The joint velocity motors follow the motor model's speed, interpolated
  // linearly across the period (the model's output is known only at the samples), within the
  // torque limit: the motor model says how fast the motor would turn, Bullet says what the
  // wheel really does against the robot's inertia and the ground.
  const int n = scenario_.substeps;
  double max_torque = 0.0;
  for (int j = 1; j <= n; ++j) {
    const double blend = static_cast<double>(j) / n;
    world_->set_wheel_targets({left_from + blend * (left_to - left_from), right_from + blend * (right_to - right_from)});
    world_->step();
    const WheelTorques tq = world_->wheel_torques();
    max_torque = std::max({max_torque, std::abs(tq.left), std::abs(tq.right)});
  }
  physics_steps_ += n;
  ++k_;

  // 8. Record.
  rec.pose = obs.pose;
  rec.reference = obs.reference;
  rec.wheels_cmd = desired;
  rec.wheels = obs.wheel_speeds;
  rec.u = {u_left, u_right};
  rec.error = tracking_error(obs.reference.pose, obs.pose);
  rec.torque = world_->wheel_torques();
  rec.torque_limited = max_torque >= 0.999 * scenario_.physics.max_wheel_torque_Nm;
  return rec;
}

}  // namespace trackbench
