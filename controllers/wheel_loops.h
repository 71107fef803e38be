// Inner wheel-speed loops (one instance per wheel): desired and measured wheel speed -> motor
// input u (paper Figure 4: E1, E2 -> U1, U2).
#pragma once

#include <Eigen/Dense>

#include "controllers/controller.h"
#include "controllers/lqr_design.h"

namespace trackbench {

// none: the desired wheel speed goes straight into the motor model as its input.
WheelLoopEntry no_wheel_loop_entry();

// Saturation shared by the loops: clamps u to [-limit, limit].
double clamp_input(double u, double limit);

// ---- lqr_servo ---------------------------------------------------------------------------------
// The paper's LQR (section IV, eqs 25-29) read as a per-wheel speed servo with integral action
// (Ogata's servo form, see controllers/lqr_design.h):
//     v(k) = v(k-1) + r(k) - y(k),   u(k) = -K x(k) + K_I v(k),
// x = WheelLoopInput::motor_state, y = WheelLoopInput::measured_radps, r = desired_radps.
// Anti-windup by conditional integration: while u is clamped, an error that would push u further
// into the limit is not added to v.
class LqrServoLoop final : public WheelSpeedLoop {
 public:
  LqrServoLoop(Eigen::RowVectorXd K_state, double K_integral, double u_limit);
  void reset() override { integrator_ = 0.0; }
  double step(const WheelLoopInput& in) override;
  const Eigen::RowVectorXd& K_state() const { return K_state_; }
  double K_integral() const { return K_integral_; }

 private:
  Eigen::RowVectorXd K_state_;
  double K_integral_;
  double u_limit_;
  double integrator_ = 0.0;  // v [rad/s summed over ticks]
};
WheelLoopEntry lqr_servo_wheel_loop_entry();

// ---- pi ----------------------------------------------------------------------------------------
// u = kp (b r - y) + ki I,  I(k) = I(k-1) + (r - y) dt   (PI with set-point weight b, Astrom and
// Hagglund, "Advanced PID Control", 2006, section 3.4). Conditional-integration anti-windup as
// for lqr_servo.
struct PiGains {
  double kp = -0.5;              // [-]
  double ki_per_s = 5.0;         // [1/s]
  double setpoint_weight = 0.0;  // b [-]
  double u_limit = 30.0;         // [rad/s]
};
class PiLoop final : public WheelSpeedLoop {
 public:
  PiLoop(const PiGains& gains, double period_s);
  void reset() override { integral_ = 0.0; }
  double step(const WheelLoopInput& in) override;

 private:
  PiGains g_;
  double period_s_;
  double integral_ = 0.0;  // [rad]
};
WheelLoopEntry pi_wheel_loop_entry();

}  // namespace trackbench
