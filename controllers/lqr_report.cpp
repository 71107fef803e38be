#include "controllers/lqr_report.h"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "controllers/lqr_design.h"

namespace trackbench {

LqrReport make_lqr_report(const LqrReportRequest& request) {
  LqrReport out;
  out.servo = request.servo;
  if (request.servo) {
    const ServoGains g = design_servo_lqr(request.motor, request.motor.C, request.q, request.r);
    const auto n = g.K_state.size();
    out.K.resize(1, n + 1);
    out.K.leftCols(n) = g.K_state;
    out.K(0, n) = -g.K_integral;
    out.K_state = g.K_state;
    out.K_integral = g.K_integral;
    out.poles = g.closed_loop_poles;
    out.residual = g.residual;
    std::ostringstream sv;
    sv << "[";
    for (Eigen::Index i = 0; i < n; ++i) sv << "x" << (i + 1) << ", ";
    sv << "v], v(k) = v(k-1) + r(k) - y(k), y = C x, u = -K [x; v] = -K_x x + K_I v";
    out.state_vector = sv.str();
  } else {
    const Eigen::MatrixXd Q = request.q * Eigen::MatrixXd::Identity(3, 3);
    const Eigen::MatrixXd R = request.r * Eigen::MatrixXd::Identity(2, 2);
    const TrackingGains g = design_tracking_lqr(request.v_r_mps, request.omega_r_radps, request.period_s, Q, R);
    out.K = g.K;
    out.poles = g.closed_loop_poles;
    out.residual = g.residual;
    out.state_vector =
        "[e_x, e_y, e_theta] robot frame; u = [v_r cos(e_theta) - v, omega_r - omega] = -K e";
  }
  return out;
}

std::string format_lqr_report(const LqrReportRequest& request, const LqrReport& report) {
  std::ostringstream o;
  o << std::setprecision(6);
  if (report.servo) {
    o << "LQR servo form (Ogata), per wheel, Q = " << request.q << " I" << report.K.cols() << ", R = "
      << request.r << ", C = [" << request.motor.C << "], Ts = " << request.motor.Ts_s << " s\n";
  } else {
    o << "LQR tracking form, Q = " << request.q << " I3, R = " << request.r << " I2, v_r = "
      << request.v_r_mps << " m/s, omega_r = " << request.omega_r_radps << " rad/s, period = "
      << request.period_s << " s (ZOH)\n";
  }
  o << "state: " << report.state_vector << "\n";
  o << "K = [";
  for (Eigen::Index i = 0; i < report.K.rows(); ++i) {
    if (i > 0) o << "; ";
    for (Eigen::Index j = 0; j < report.K.cols(); ++j) o << (j > 0 ? " " : "") << report.K(i, j);
  }
  o << "]\n";
  if (report.servo) {
    o << "K_x (on the motor state) = [";
    for (Eigen::Index j = 0; j < report.K_state.size(); ++j) o << (j > 0 ? " " : "") << report.K_state(j);
    o << "]   paper: [" << kPaperPrintedK[0] << " " << kPaperPrintedK[1] << "]";
    if (report.K_state.size() == 2)
      o << "   difference: [" << report.K_state(0) - kPaperPrintedK[0] << " "
        << report.K_state(1) - kPaperPrintedK[1] << "]";
    o << "\nK_I (integral gain, not printed in the paper) = " << report.K_integral << "\n";
  }
  o << "closed-loop poles (eig(A - B K)):\n";
  for (Eigen::Index i = 0; i < report.poles.size(); ++i) {
    const std::complex<double> z = report.poles(i);
    o << "  " << z.real() << (z.imag() < 0 ? " - " : " + ") << std::abs(z.imag()) << "j   |z| = " << std::abs(z)
      << "\n";
  }
  o << "DARE relative residual: " << std::setprecision(2) << report.residual << "\n";
  return o.str();
}

}  // namespace trackbench
