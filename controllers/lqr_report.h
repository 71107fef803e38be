// The data behind `trackbench lqr`: the LQR gain for a motor model and weights (servo form, the
// paper's LQR) or for the tracking-error model at a reference speed (tracking form), with the
// closed-loop poles, printed beside the paper's K = [-0.7824 0.01].
#pragma once

#include <Eigen/Dense>
#include <string>

#include "core/motor_model.h"

namespace trackbench {

// The gain printed in the paper (section IV), for comparison only: never used in a design.
inline constexpr double kPaperPrintedK[2] = {-0.7824, 0.01};

struct LqrReportRequest {
  bool servo = true;  // true: per-wheel speed servo on `motor`; false: unicycle tracking form
  // Servo form: Q = q I_{n+1} on [x1 .. xn, v], R = r. Tracking form: Q = q I3, R = r I2.
  double q = 0.98;
  double r = 30.2;
  MotorModelParams motor;  // servo form only; its C is the servo's output row
  // Tracking form only.
  double v_r_mps = 2.0 * 3.14159265358979323846 / 200.0;  // the paper circle at 200 s per lap
  double omega_r_radps = 2.0 * 3.14159265358979323846 / 200.0;
  double period_s = 0.01;
};

struct LqrReport {
  bool servo = true;
  std::string state_vector;  // e.g. "[x1 (wheel speed), x2, v (integral of r - y)]"
  Eigen::MatrixXd K;         // the full LQR gain, u = -K state
  Eigen::RowVectorXd K_state;  // servo: the part on the motor state (compare with the paper)
  double K_integral = 0.0;     // servo: K_I in u = -K_state x + K_I v
  Eigen::VectorXcd poles;      // closed loop, eig(A - B K)
  double residual = 0.0;       // relative DARE residual (controllers/riccati.h)
};

// Throws RiccatiError (with a message) when the design has no stabilising solution, or
// std::invalid_argument for a malformed motor model.
LqrReport make_lqr_report(const LqrReportRequest& request);

// Human-readable report: gain, integral gain, poles with |z|, and the paper's printed K beside
// the servo gain with the difference.
std::string format_lqr_report(const LqrReportRequest& request, const LqrReport& report);

}  // namespace trackbench
