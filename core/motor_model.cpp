#include "core/motor_model.h"

#include <cmath>

namespace trackbench {

namespace {
std::string shape(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + " x " + std::to_string(m.cols());
}
}  // namespace

std::string MotorModelParams::check() const {
  const auto n = G.rows();
  if (n < 1 || G.cols() != n) return "G: expected a square matrix, got " + shape(G);
  if (H.rows() != n || H.cols() != 1)
    return "H: expected " + std::to_string(n) + " x 1, got " + shape(H);
  if (C.rows() != 1 || C.cols() != n)
    return "C: expected 1 x " + std::to_string(n) + ", got " + shape(C);
  if (D.rows() != 1 || D.cols() != 1) return "D: expected 1 x 1, got " + shape(D);
  if (!G.allFinite()) return "G: entries must be finite";
  if (!H.allFinite()) return "H: entries must be finite";
  if (!C.allFinite()) return "C: entries must be finite";
  if (!D.allFinite()) return "D: entries must be finite";
  if (!(Ts_s > 0.0) || !std::isfinite(Ts_s)) return "Ts_s: expected a number > 0";
  return "";
}

double MotorModelParams::dc_gain() const {
  const auto n = G.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  return (C * (I - G).partialPivLu().solve(H) + D)(0, 0);
}

MotorModelParams paper_motor_model() {
  MotorModelParams p;
  p.G.resize(2, 2);
  p.G << 0.6494, 0.0084, -64.6204, 0.5769;
  p.H.resize(2, 1);
  p.H << 0.3506, 64.6204;
  p.C.resize(1, 2);
  p.C << 1.0, 0.0;
  p.D = Eigen::MatrixXd::Zero(1, 1);
  p.Ts_s = 0.01;
  return p;
}

MotorModel::MotorModel(const MotorModelParams& params)
    : params_(params), x_(Eigen::VectorXd::Zero(params.G.rows())) {}

double MotorModel::output(double u) const { return (params_.C * x_)(0, 0) + params_.D(0, 0) * u; }

double MotorModel::state_output() const { return (params_.C * x_)(0, 0); }

void MotorModel::advance(double u) { x_ = params_.G * x_ + params_.H * u; }

}  // namespace trackbench
