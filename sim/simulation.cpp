#include "sim/simulation.h"

#include "plugins/guard.h"
#include "sim/kinematic_plant.h"
#include "sim/plant_effects.h"
#include "sim/wheel_motors.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <stdexcept>

namespace trackbench {

namespace {

double clamp_abs(double v, double limit, bool& hit) {
  if (std::abs(v) > limit) hit = true;
  return std::clamp(v, -limit, limit);
}

// "v = nan" for each non-finite number of the command that is used, or "".
std::string non_finite_command(const Command& cmd) {
  std::string bad;
  const auto check = [&bad](const char* name, double v) {
    if (!std::isfinite(v)) bad += (bad.empty() ? "" : ", ") + std::string(name) + " = " + format_value(v);
  };
  if (cmd.kind == Command::Kind::kTwist) {
    check("v", cmd.twist.v);
    check("omega", cmd.twist.omega);
  } else {
    check("left", cmd.wheels.left);
    check("right", cmd.wheels.right);
  }
  return bad;
}

}  // namespace

ControllerSetup controller_setup(const Scenario& scenario) {
  ControllerSetup setup;
  setup.geometry = scenario.wheels.geometry;
  setup.period_s = scenario.period_s;
  setup.max_wheel_speed_radps = scenario.max_wheel_speed_radps;
  setup.seed = scenario.seed;
  setup.step_timeout_s = scenario.step_timeout_s;
  return setup;
}

Simulation::Simulation(const Scenario& scenario, std::unique_ptr<Plant> plant, std::unique_ptr<Controller> controller)
    : scenario_(scenario), left_model_(scenario.motor), right_model_(scenario.motor), noise_(scenario.seed) {
  if (plant) {
    plant_ = std::move(plant);
  } else {
    // The simulated robot: the plant the scenario names, behind its latency and sensors if any.
    if (scenario.plant.model == Scenario::PlantSettings::Model::kKinematic) {
      plant_ = std::make_unique<KinematicPlant>(scenario);
    } else {
      auto bullet = std::make_unique<BulletPlant>(scenario);
      bullet_ = bullet.get();
      plant_ = std::move(bullet);
    }
    if (scenario.plant.has_sensor_or_actuator_effects())
      plant_ = std::make_unique<SensedPlant>(std::move(plant_), scenario);
  }
  trajectory_ = find_trajectory(scenario.reference.choice)->create(scenario.reference.params);
  controller_ = controller ? std::move(controller)
                           : find_controller(scenario.controller.choice)
                                 ->create(scenario.controller.params, controller_setup(scenario));
  const WheelLoopSetup loop_setup{scenario.motor, scenario.period_s};
  const WheelLoopEntry* loop = find_wheel_loop(scenario.inner_loop.choice);
  left_loop_ = loop->create(scenario.inner_loop.params, loop_setup);
  right_loop_ = loop->create(scenario.inner_loop.params, loop_setup);

  Observation first;
  const PlantMeasurement m = plant_->measure();
  first.pose = m.has_odometry ? m.odometry : m.pose;
  first.wheel_speeds = m.wheel_speeds;
  first.reference = trajectory_->sample(0.0);
  first.preview = trajectory_->sample(controller_->preview_horizon_s());
  fill_horizon(first);
  // A reset that fails ends the run at its first tick (status controller_error), as a step would.
  try {
    controller_->reset(first);
  } catch (const ControllerTimeout&) {
    throw;
  } catch (const ControllerInterrupted&) {
    throw;
  } catch (const std::exception& e) {
    reset_failure_ = dynamic_cast<const ControllerFailure*>(&e)
                         ? std::string(e.what())
                         : "controller '" + scenario.controller.choice + "' failed in reset(): " + e.what();
  }
  left_loop_->reset();
  right_loop_->reset();
}

void Simulation::fill_horizon(Observation& obs) const {
  const int n = controller_->preview_samples();
  obs.horizon.clear();
  for (int i = 1; i <= n; ++i) obs.horizon.push_back(trajectory_->sample(obs.t + i * scenario_.period_s));
}

std::vector<InputPiece> Simulation::delayed_inputs(const MotorInputs& u, double delay_s) {
  const double period = scenario_.period_s;
  // The delay in whole ticks and the rest, snapped to the tick within rounding, so that a delay of
  // m periods is m whole ticks (the command switches at the tick, as plant.latency_ticks does).
  double ticks = std::floor(delay_s / period);
  double offset = delay_s - ticks * period;
  if (offset > period * (1.0 - 1e-9)) {
    ticks += 1.0;
    offset = 0.0;
  } else if (offset < period * 1e-9) {
    offset = 0.0;
  }
  PendingInputs next{k_ + static_cast<std::int64_t>(ticks), offset, u};
  if (!pending_.empty()) {  // a command never takes effect before an earlier one
    const PendingInputs& last = pending_.back();
    if (next.tick < last.tick || (next.tick == last.tick && next.offset_s < last.offset_s)) {
      next.tick = last.tick;
      next.offset_s = last.offset_s;
    }
  }
  pending_.push_back(next);

  std::vector<InputPiece> pieces;
  double at = 0.0;  // into the period [s]
  while (!pending_.empty() && pending_.front().tick == k_) {
    const PendingInputs& p = pending_.front();
    if (p.offset_s > at) {
      pieces.push_back(InputPiece{p.offset_s - at, in_effect_});
      at = p.offset_s;
    }
    in_effect_ = p.u;
    pending_.pop_front();
  }
  pieces.push_back(InputPiece{period - at, in_effect_});
  return pieces;
}

void Simulation::add_noise(Observation& obs) {
  // Always six draws per tick in the same order, so one std = 0 does not shift the others.
  const SensorNoise& n = scenario_.noise;
  obs.pose.x += n.pose_xy_std_m * noise_.normal();
  obs.pose.y += n.pose_xy_std_m * noise_.normal();
  obs.pose.theta = wrap_angle(obs.pose.theta + n.pose_theta_std_rad * noise_.normal());
  obs.wheel_speeds.left += n.wheel_speed_std_radps * noise_.normal();
  obs.wheel_speeds.right += n.wheel_speed_std_radps * noise_.normal();
  (void)noise_.normal();  // keep the pairs of Box-Muller aligned to the tick
}

TickRecord Simulation::tick() {
  if (done()) throw std::logic_error("Simulation::tick called after the last tick");
  if (!reset_failure_.empty()) throw ControllerFailure(reset_failure_ + " at tick 0 (t = 0 s)");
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
  fill_horizon(obs);

  // 2. Measurement, and the sensor noise the controller sees on it.
  const PlantMeasurement m = plant_->measure();
  obs.pose = m.has_odometry ? m.odometry : m.pose;  // what the robot believes, the log keeps the truth
  obs.wheel_speeds = m.wheel_speeds;
  if (scenario_.noise.any()) add_noise(obs);

  // 3. Controller. A failure or a non-finite command stops the run here, before the plant moves.
  Command cmd;
  try {
    const auto started = std::chrono::steady_clock::now();
    cmd = controller_->step(obs);
    rec.step_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  } catch (const ControllerFailure& e) {
    throw ControllerFailure(std::string(e.what()) + " at tick " + std::to_string(k_) + " (t = " + format_value(rec.t) + " s)");
  } catch (const ControllerTimeout&) {  // a guarded controller past its deadline: its own status
    throw;
  } catch (const ControllerInterrupted&) {  // the stop flag, while a guarded controller ran
    throw;
  } catch (const std::exception& e) {
    // A built-in's design that fails on the way (lqr_tracking's or mpc_ltv's Riccati equation at a
    // new reference speed) ends the run as a failed controller, not the program.
    throw ControllerFailure("controller '" + scenario_.controller.choice + "' failed in step(): " + e.what() +
                            " at tick " + std::to_string(k_) + " (t = " + format_value(rec.t) + " s)");
  }
  if (const std::string bad = non_finite_command(cmd); !bad.empty())
    throw ControllerFailure("controller '" + scenario_.controller.choice + "' returned a non-finite command (" + bad +
                            ") at tick " + std::to_string(k_) + " (t = " + format_value(rec.t) + " s)");

  // 4. Inverse kinematics (paper eqs 16, 17) and the wheel-speed clamp.
  WheelSpeeds desired = cmd.kind == Command::Kind::kTwist ? inverse_kinematics(geometry, cmd.twist) : cmd.wheels;
  desired.left = clamp_abs(desired.left, scenario_.max_wheel_speed_radps, rec.speed_limited);
  desired.right = clamp_abs(desired.right, scenario_.max_wheel_speed_radps, rec.speed_limited);
  rec.twist_cmd = forward_kinematics(geometry, desired);

  // 5. Inner wheel-speed loops: desired and measured speed -> motor input.
  // The loops read the motor states of the controller's own copy of the nominal model, run on the
  // same inputs: the plant's motors may differ (plant.motor_*) or see the inputs late
  // (plant.latency_ticks). Without a mismatch the copy holds the plant's states bit for bit.
  const MotorInputs u{left_loop_->step({desired.left, obs.wheel_speeds.left, left_model_.state()}),
                      right_loop_->step({desired.right, obs.wheel_speeds.right, right_model_.state()})};

  // 6. Plant: the motors and the robot run one control period, with the inputs computed now or,
  // when the computation is late (control.compute_delay), the earlier ones held until these take
  // effect.
  PlantReport report;
  using Delay = Scenario::ComputeDelay::Mode;
  if (scenario_.compute_delay.mode == Delay::kNone) {
    left_model_.advance(u.left);
    right_model_.advance(u.right);
    report = plant_->advance(u, desired);
  } else {
    const double delay_s = scenario_.compute_delay.mode == Delay::kFixed ? scenario_.compute_delay.fixed_s : rec.step_time_s;
    const std::vector<InputPiece> pieces = delayed_inputs(u, delay_s);
    (void)advance_wheel_motors(left_model_, right_model_, pieces);
    report = pieces.size() == 1 ? plant_->advance(pieces.front().u, desired) : plant_->advance_pieces(pieces, desired);
  }
  ++k_;

  // 7. Record.
  rec.pose = m.pose;  // the truth, so the error columns say how well the robot really tracked
  rec.has_pose = m.has_pose;
  rec.reference = obs.reference;
  rec.wheels_cmd = desired;
  rec.wheels = m.wheel_speeds;
  rec.u = u;
  rec.error = tracking_error(obs.reference.pose, m.pose);
  rec.torque = report.torque;
  rec.torque_limited = report.torque_limited;
  rec.link_fault = report.link_fault;
  return rec;
}

}  // namespace trackbench
