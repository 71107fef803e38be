#include "controllers/wheel_loops.h"

#include <algorithm>
#include <cmath>

namespace trackbench {

namespace {
class PassThrough final : public WheelSpeedLoop {
 public:
  double step(const WheelLoopInput& in) override { return in.desired_radps; }
};

// A generous default: the wheel speeds of the paper's circle are below 1 rad/s and those of the
// faster test trajectories below 10 rad/s, so the clamp only binds when a user lowers it to model
// a supply-voltage limit.
constexpr double kDefaultULimit = 30.0;  // [rad/s of commanded wheel speed]

ParamSpec u_limit_spec() {
  return ParamSpec::number("u_limit", kDefaultULimit, "rad/s",
                           "the motor input is clamped to [-u_limit, u_limit]; too low and the "
                           "robot cannot reach the reference speed")
      .greater_than(0);
}

// True when adding `error` to an integrator whose gain has sign `gain_sign` would push a clamped
// output further into its limit.
bool winds_up(double u_unclamped, double limit, double error, double gain) {
  return std::abs(u_unclamped) > limit && error * gain * u_unclamped > 0.0;
}
}  // namespace

double clamp_input(double u, double limit) { return std::clamp(u, -limit, limit); }

WheelLoopEntry no_wheel_loop_entry() {
  WheelLoopEntry e;
  e.name = "none";
  e.summary = "desired wheel speed is the motor input (the motor model has unit DC gain)";
  e.create = [](const ParamSet&, const WheelLoopSetup&) { return std::make_unique<PassThrough>(); };
  return e;
}

// ---- lqr_servo ---------------------------------------------------------------------------------

LqrServoLoop::LqrServoLoop(Eigen::RowVectorXd K_state, double K_integral, double u_limit)
    : K_state_(std::move(K_state)), K_integral_(K_integral), u_limit_(u_limit) {}

double LqrServoLoop::step(const WheelLoopInput& in) {
  if (in.motor_state.size() != K_state_.size())
    throw std::invalid_argument("lqr_servo: motor_state has " + std::to_string(in.motor_state.size()) +
                                " entries, the design has " + std::to_string(K_state_.size()));
  const double error = in.desired_radps - in.measured_radps;
  const double state_term = -(K_state_ * in.motor_state)(0);
  const double u = state_term + K_integral_ * (integrator_ + error);
  if (!winds_up(u, u_limit_, error, K_integral_)) integrator_ += error;
  return clamp_input(state_term + K_integral_ * integrator_, u_limit_);
}

WheelLoopEntry lqr_servo_wheel_loop_entry() {
  WheelLoopEntry e;
  e.name = "lqr_servo";
  e.summary = "the paper's LQR: per-wheel speed servo with integral action (Ogata servo form)";
  e.params = {
      ParamSpec::number("q", 0.98, "",
                        "Q = q I on the augmented state [x1, x2, v] (paper: 0.98); larger gives a "
                        "faster, more aggressive servo")
          .greater_than(0),
      ParamSpec::number("r", 30.2, "", "R, the weight on the motor input (paper: 30.2)").greater_than(0),
      u_limit_spec(),
  };
  e.create = [](const ParamSet& p, const WheelLoopSetup& setup) -> std::unique_ptr<WheelSpeedLoop> {
    // The design uses the motor model's own output row C: models/motor_paper.yaml gives
    // C = [1 0] (state 1 is the wheel speed, paper-notes). With the printed C = [0 1] the
    // integrator mode is unreachable and the solver says so.
    const ServoGains g = design_servo_lqr(setup.motor, setup.motor.C, p.number("q"), p.number("r"));
    return std::make_unique<LqrServoLoop>(g.K_state, g.K_integral, p.number("u_limit"));
  };
  return e;
}

// ---- pi ----------------------------------------------------------------------------------------

PiLoop::PiLoop(const PiGains& gains, double period_s) : g_(gains), period_s_(period_s) {}

double PiLoop::step(const WheelLoopInput& in) {
  const double error = in.desired_radps - in.measured_radps;
  const double p_term = g_.kp * (g_.setpoint_weight * in.desired_radps - in.measured_radps);
  const double candidate = integral_ + error * period_s_;
  const double u = p_term + g_.ki_per_s * candidate;
  if (!winds_up(u, g_.u_limit, error, g_.ki_per_s)) integral_ = candidate;
  return clamp_input(p_term + g_.ki_per_s * integral_, g_.u_limit);
}

WheelLoopEntry pi_wheel_loop_entry() {
  WheelLoopEntry e;
  e.name = "pi";
  e.summary = "PI on wheel speed with set-point weighting and anti-windup";
  // Defaults for the paper's motor (poles 0.613 +- 0.736j, |z| = 0.958, 80 % overshoot): a grid
  // search over (kp, ki) of the closed loop's spectral radius shows that positive kp makes the
  // resonance worse (kp = 0.2, ki = 10: |z| = 1.03, unstable) and that negative kp damps it, the
  // same sign as the paper's LQR gain on the speed (K1 = -0.78, u = +0.78 x1). kp = -0.5,
  // ki = 5 1/s puts every pole at |z| <= 0.911 (plant: 0.958), no overshoot-driven ringing; the
  // set-point weight b = 0 keeps the negative kp from kicking u the wrong way on a step of r.
  e.params = {
      ParamSpec::number("kp", -0.5, "",
                        "proportional gain on (b r - y); negative damps the paper motor's resonance, "
                        "positive above ~0.1 destabilises it"),
      ParamSpec::number("ki", 5.0, "1/s",
                        "integral gain on the speed error; the only source of zero steady-state error")
          .at_least(0),
      ParamSpec::number("setpoint_weight", 0.0, "",
                        "b: share of the reference in the proportional term (0: proportional on "
                        "measurement only)")
          .at_least(0)
          .at_most(1),
      u_limit_spec(),
  };
  e.create = [](const ParamSet& p, const WheelLoopSetup& setup) -> std::unique_ptr<WheelSpeedLoop> {
    PiGains g;
    g.kp = p.number("kp");
    g.ki_per_s = p.number("ki");
    g.setpoint_weight = p.number("setpoint_weight");
    g.u_limit = p.number("u_limit");
    return std::make_unique<PiLoop>(g, setup.period_s);
  };
  return e;
}

}  // namespace trackbench
