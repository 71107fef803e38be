// The identified DC-motor model of the paper (section V): one discrete single-input,
// single-output state-space model per wheel,
//     x(k+1) = G x(k) + H u(k),   y(k) = C x(k) + D u(k),   sample time Ts.
// u is the motor input (a normalised voltage expressed in rad/s of commanded wheel speed) and
// y the wheel speed in rad/s.
#pragma once

#include <Eigen/Dense>
#include <string>

namespace trackbench {

// The largest state order a motor model may have (docs/outputs.md, Limits). A DC motor is
// order 1 or 2 (the paper's is 2); every tick costs n^2 per wheel and the checks at load
// (eigenvalues, LQR) n^3, so a 1500 x 1500 G ran for minutes.
inline constexpr int kMaxMotorOrder = 8;

struct MotorModelParams {
  Eigen::MatrixXd G;  // n x n
  Eigen::MatrixXd H;  // n x 1
  Eigen::MatrixXd C;  // 1 x n
  Eigen::MatrixXd D;  // 1 x 1
  double Ts_s = 0.01;

  // Empty string if the dimensions fit together, the order is at most kMaxMotorOrder and every
  // entry is finite, otherwise the name of the offending matrix and why ("H: expected 2 x 1, got
  // 3 x 1").
  std::string check() const;
  int order() const { return static_cast<int>(G.rows()); }
  // Steady-state output for a unit constant input: C (I - G)^-1 H + D.
  double dc_gain() const;
};

// The paper's identified model (section V) with C = [1 0], D = 0, Ts = 10 ms: the numbers of
// models/motor_paper.yaml, for code that runs without files (tests, the board emulator). A test
// checks that the two agree.
MotorModelParams paper_motor_model();

// The same motor with its DC gain scaled by `gain_scale` (H and D scaled, so C (I - G)^-1 H + D
// scales exactly) and its dynamics `bandwidth_scale` times faster at the same damping and DC gain:
// the continuous equivalent A = logm(G) / Ts, B = A (G - I)^-1 H (zero-order hold) becomes
// (s A, s B), every eigenvalue scaled by s (natural frequency s wn, zeta unchanged, DC gain
// -C A^-1 B + D unchanged), and is re-discretised with the zero-order hold:
// expm([s A, s B; 0, 0] Ts) = [G', H'; 0, 1]. A scale of exactly 1 returns the matrices as they
// are, bit for bit. Throws std::invalid_argument when G has no real logarithm (an eigenvalue on
// the negative real axis or zero: no continuous model behind it), when G - I is singular
// (an integrator), or for a scale that is not finite and > 0.
MotorModelParams scaled_motor_model(const MotorModelParams& nominal, double gain_scale, double bandwidth_scale);

// The state of one motor; the model parameters are shared and immutable.
class MotorModel {
 public:
  explicit MotorModel(const MotorModelParams& params);

  void reset() { x_.setZero(); }
  // Output for input u at the current sample: y(k) = C x(k) + D u.
  double output(double u) const;
  // Advances one sample: x(k+1) = G x(k) + H u(k).
  void advance(double u);
  // Output of the state alone, C x(k) (what the wheel speed is before the next input).
  double state_output() const;
  const Eigen::VectorXd& state() const { return x_; }
  const MotorModelParams& params() const { return params_; }

 private:
  MotorModelParams params_;
  Eigen::VectorXd x_;
};

}  // namespace trackbench
