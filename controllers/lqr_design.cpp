#include "controllers/lqr_design.h"

#include <Eigen/Eigenvalues>

namespace trackbench {

ServoAugmented servo_augment(const Eigen::MatrixXd& G, const Eigen::MatrixXd& H,
                             const Eigen::MatrixXd& output_row) {
  const auto n = G.rows();
  if (G.cols() != n || H.rows() != n || H.cols() != 1 || output_row.rows() != 1 || output_row.cols() != n)
    throw RiccatiError("servo_augment: expected G n x n, H n x 1 and C 1 x n");
  ServoAugmented a;
  a.G = Eigen::MatrixXd::Zero(n + 1, n + 1);
  a.G.topLeftCorner(n, n) = G;
  a.G.bottomLeftCorner(1, n) = -output_row * G;
  a.G(n, n) = 1.0;
  a.H = Eigen::MatrixXd::Zero(n + 1, 1);
  a.H.topRows(n) = H;
  a.H(n, 0) = -(output_row * H)(0, 0);
  return a;
}

ServoGains design_servo_lqr(const MotorModelParams& motor, const Eigen::MatrixXd& output_row,
                            const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) {
  if (const std::string problem = motor.check(); !problem.empty())
    throw RiccatiError("design_servo_lqr: motor model: " + problem);
  const ServoAugmented aug = servo_augment(motor.G, motor.H, output_row);
  const DareSolution sol = solve_dare(aug.G, aug.H, Q, R);
  const auto n = motor.G.rows();
  ServoGains g;
  g.K_state = sol.K.leftCols(n);
  g.K_integral = -sol.K(0, n);
  g.S = sol.S;
  g.residual = sol.residual;
  g.closed_loop_poles = Eigen::EigenSolver<Eigen::MatrixXd>(aug.G - aug.H * sol.K, false).eigenvalues();
  return g;
}

ServoGains design_servo_lqr(const MotorModelParams& motor, const Eigen::MatrixXd& output_row, double q,
                            double r) {
  const auto n = motor.G.rows();
  return design_servo_lqr(motor, output_row, q * Eigen::MatrixXd::Identity(n + 1, n + 1),
                          Eigen::MatrixXd::Constant(1, 1, r));
}

ContinuousLinearSystem tracking_error_model(double v_r_mps, double omega_r_radps) {
  ContinuousLinearSystem s;
  s.A = Eigen::MatrixXd::Zero(3, 3);
  s.A(0, 1) = omega_r_radps;
  s.A(1, 0) = -omega_r_radps;
  s.A(1, 2) = v_r_mps;
  s.B = Eigen::MatrixXd::Zero(3, 2);
  s.B(0, 0) = 1.0;
  s.B(2, 1) = 1.0;
  return s;
}

TrackingGains design_tracking_lqr(double v_r_mps, double omega_r_radps, double period_s,
                                  const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) {
  const ContinuousLinearSystem c = tracking_error_model(v_r_mps, omega_r_radps);
  TrackingGains g;
  g.discrete = zoh_discretize(c.A, c.B, period_s);
  const DareSolution sol = solve_dare(g.discrete.A, g.discrete.B, Q, R);
  g.K = sol.K;
  g.S = sol.S;
  g.residual = sol.residual;
  g.closed_loop_poles =
      Eigen::EigenSolver<Eigen::MatrixXd>(g.discrete.A - g.discrete.B * sol.K, false).eigenvalues();
  return g;
}

}  // namespace trackbench
