#include "core/motor_model.h"

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <complex>
#include <stdexcept>

namespace trackbench {

namespace {
std::string shape(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + " x " + std::to_string(m.cols());
}
}  // namespace

std::string MotorModelParams::check() const {
  const auto n = G.rows();
  if (n < 1 || G.cols() != n) return "G: expected a square matrix, got " + shape(G);
  if (n > kMaxMotorOrder)
    return "G: a model of order " + std::to_string(n) + " (G is " + shape(G) + "); at most " +
           std::to_string(kMaxMotorOrder) + " states (a DC motor has 1 or 2)";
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

MotorModelParams scaled_motor_model(const MotorModelParams& nominal, double gain_scale, double bandwidth_scale) {
  if (!(gain_scale > 0.0) || !std::isfinite(gain_scale)) throw std::invalid_argument("gain scale must be finite and > 0");
  if (!(bandwidth_scale > 0.0) || !std::isfinite(bandwidth_scale))
    throw std::invalid_argument("bandwidth scale must be finite and > 0");
  MotorModelParams out = nominal;
  if (bandwidth_scale != 1.0) {
    const auto n = nominal.G.rows();
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
    // The principal logarithm is real only when no eigenvalue of G lies on the closed negative
    // real axis; its imaginary parts then stay in (-pi, pi) / Ts (no aliased mode).
    const Eigen::VectorXcd eig = nominal.G.eigenvalues();
    for (Eigen::Index i = 0; i < eig.size(); ++i) {
      const std::complex<double> l = eig(i);
      if (std::abs(l) < 1e-12 || (std::abs(l.imag()) <= 1e-12 * std::max(1.0, std::abs(l)) && l.real() < 0.0))
        throw std::invalid_argument("G has the eigenvalue " + std::to_string(l.real()) +
                                    " on the negative real axis (or zero): the discrete model has no real "
                                    "matrix logarithm, so no continuous model to scale");
    }
    const Eigen::MatrixXd G_minus_I = nominal.G - I;
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(G_minus_I);
    if (!lu.isInvertible()) throw std::invalid_argument("G - I is singular (the model has an integrator)");
    const Eigen::MatrixXd A = nominal.G.log() / nominal.Ts_s;
    const Eigen::MatrixXd B = A * lu.solve(nominal.H);
    // Zero-order hold of (s A, s B) through the exponential of the augmented matrix.
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 1, n + 1);
    M.topLeftCorner(n, n) = bandwidth_scale * A * nominal.Ts_s;
    M.topRightCorner(n, 1) = bandwidth_scale * B * nominal.Ts_s;
    const Eigen::MatrixXd E = M.exp();
    out.G = E.topLeftCorner(n, n);
    out.H = E.topRightCorner(n, 1);
  }
  if (gain_scale != 1.0) {
    out.H *= gain_scale;
    out.D *= gain_scale;
  }
  return out;
}

MotorModel::MotorModel(const MotorModelParams& params)
    : params_(params), x_(Eigen::VectorXd::Zero(params.G.rows())) {}

double MotorModel::output(double u) const { return (params_.C * x_)(0, 0) + params_.D(0, 0) * u; }

double MotorModel::state_output() const { return (params_.C * x_)(0, 0); }

void MotorModel::advance(double u) { x_ = params_.G * x_ + params_.H * u; }

}  // namespace trackbench
