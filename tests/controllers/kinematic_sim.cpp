#include "kinematic_sim.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/kinematics.h"

namespace trackbench::testing {

MotorModelParams paper_motor() { return paper_motor_model(); }

std::unique_ptr<Controller> make_default_controller(const std::string& name, double period_s) {
  const ControllerEntry* entry = find_controller(name);
  if (!entry) throw std::invalid_argument("no controller named " + name);
  const ParamSet params = defaults_of(entry->params);
  if (entry->check) {
    const std::string problem = entry->check(params);
    if (!problem.empty()) throw std::invalid_argument(name + ": " + problem);
  }
  ControllerSetup setup;
  setup.period_s = period_s;
  return entry->create(params, setup);
}

KinematicRun run_kinematic(Controller& controller, const Trajectory& trajectory, const KinematicSimConfig& cfg) {
  const WheelLoopEntry* loop_entry = find_wheel_loop(cfg.wheel_loop);
  if (!loop_entry) throw std::invalid_argument("no wheel loop named " + cfg.wheel_loop);
  WheelLoopSetup loop_setup{cfg.motor, cfg.dt_s};
  const ParamSet loop_params = defaults_of(loop_entry->params);
  auto loop_left = loop_entry->create(loop_params, loop_setup);
  auto loop_right = loop_entry->create(loop_params, loop_setup);
  MotorModel motor_left(cfg.motor), motor_right(cfg.motor);

  KinematicRun run;
  Pose2 pose = cfg.start;
  const auto steps = static_cast<long>(std::llround(cfg.duration_s / cfg.dt_s));
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * cfg.dt_s;
    Observation obs;
    obs.t = t;
    obs.pose = pose;
    obs.wheel_speeds = {motor_left.state_output(), motor_right.state_output()};
    obs.reference = trajectory.sample(t);
    obs.preview = controller.preview_horizon_s() > 0.0 ? trajectory.sample(t + controller.preview_horizon_s())
                                                       : obs.reference;
    // The horizon as the simulator gives it: the reference one control period apart.
    for (int i = 0; i < controller.preview_samples(); ++i) obs.horizon.push_back(trajectory.sample(t + (i + 1) * cfg.dt_s));
    const TrackingError e = tracking_error(obs.reference.pose, pose);
    if (!std::isfinite(e.norm)) {
      run.finite = false;
      break;
    }
    run.max_error_norm_m = std::max(run.max_error_norm_m, e.norm);
    run.max_abs_ex_m = std::max(run.max_abs_ex_m, std::abs(e.ex));
    run.max_abs_ey_m = std::max(run.max_abs_ey_m, std::abs(e.ey));
    if (2 * k >= steps) run.max_error_after_half_m = std::max(run.max_error_after_half_m, e.norm);
    run.final_error_m = e.norm;
    if (k == steps) break;

    if (k == 0) controller.reset(obs);
    const Command cmd = controller.step(obs);
    const WheelSpeeds desired =
        cmd.kind == Command::Kind::kTwist ? inverse_kinematics(cfg.geometry, cmd.twist) : cmd.wheels;
    const double u_left =
        loop_left->step({desired.left, obs.wheel_speeds.left, motor_left.state()});
    const double u_right =
        loop_right->step({desired.right, obs.wheel_speeds.right, motor_right.state()});
    motor_left.advance(u_left);
    motor_right.advance(u_right);
    // The motor model gives the wheel speed at the samples; over the tick the mean of the two
    // samples (trapezoid) stands for the continuous speed.
    const WheelSpeeds mean{0.5 * (obs.wheel_speeds.left + motor_left.state_output()),
                           0.5 * (obs.wheel_speeds.right + motor_right.state_output())};
    pose = integrate_unicycle(pose, forward_kinematics(cfg.geometry, mean), cfg.dt_s);
  }
  run.axis_max_norm_m = std::hypot(run.max_abs_ex_m, run.max_abs_ey_m);
  run.final_pose = pose;
  return run;
}

}  // namespace trackbench::testing
