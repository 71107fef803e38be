#include "controllers/riccati.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <unsupported/Eigen/MatrixFunctions>

namespace trackbench {

namespace {

std::string shape(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + " x " + std::to_string(m.cols());
}

[[noreturn]] void fail(const std::string& what) { throw RiccatiError("solve_dare: " + what); }

void check_inputs(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                  const Eigen::MatrixXd& R) {
  const auto n = A.rows();
  if (n < 1 || A.cols() != n) fail("A: expected a square matrix, got " + shape(A));
  if (B.rows() != n || B.cols() < 1)
    fail("B: expected " + std::to_string(n) + " x m (m >= 1), got " + shape(B));
  const auto m = B.cols();
  if (Q.rows() != n || Q.cols() != n)
    fail("Q: expected " + std::to_string(n) + " x " + std::to_string(n) + ", got " + shape(Q));
  if (R.rows() != m || R.cols() != m)
    fail("R: expected " + std::to_string(m) + " x " + std::to_string(m) + ", got " + shape(R));
  if (!A.allFinite()) fail("A: entries must be finite");
  if (!B.allFinite()) fail("B: entries must be finite");
  if (!Q.allFinite()) fail("Q: entries must be finite");
  if (!R.allFinite()) fail("R: entries must be finite");
  // Symmetry to a tolerance relative to the matrix: values typed in a scenario are symmetric
  // exactly, values computed (C'C) to round-off.
  const double q_scale = std::max(1.0, Q.norm());
  if ((Q - Q.transpose()).norm() > 1e-12 * q_scale) fail("Q: must be symmetric");
  const double r_scale = std::max(1.0, R.norm());
  if ((R - R.transpose()).norm() > 1e-12 * r_scale) fail("R: must be symmetric");
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> r_eig(R, Eigen::EigenvaluesOnly);
  if (!(r_eig.eigenvalues().minCoeff() > 0.0)) {
    std::ostringstream msg;
    msg << "R: must be positive definite (smallest eigenvalue " << r_eig.eigenvalues().minCoeff() << ")";
    fail(msg.str());
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> q_eig(Q, Eigen::EigenvaluesOnly);
  if (q_eig.eigenvalues().minCoeff() < -1e-12 * q_scale) {
    std::ostringstream msg;
    msg << "Q: must be positive semi-definite (smallest eigenvalue " << q_eig.eigenvalues().minCoeff()
        << ")";
    fail(msg.str());
  }
}

}  // namespace

double spectral_radius(const Eigen::MatrixXd& M) {
  Eigen::EigenSolver<Eigen::MatrixXd> eig(M, false);
  return eig.eigenvalues().cwiseAbs().maxCoeff();
}

std::string stabilisability_problem(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  const auto n = A.rows();
  Eigen::EigenSolver<Eigen::MatrixXd> eig(A, false);
  const Eigen::MatrixXcd Bc = B.cast<std::complex<double>>();
  const Eigen::MatrixXcd Ac = A.cast<std::complex<double>>();
  // Modes within 1e-9 of the unit circle count as unstable: a marginal mode that B cannot reach
  // leaves no stabilising solution, and the doubling iteration would then stall.
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::complex<double> z = eig.eigenvalues()(i);
    if (std::abs(z) < 1.0 - 1e-9) continue;
    Eigen::MatrixXcd pbh(n, n + B.cols());
    pbh << Ac - z * Eigen::MatrixXcd::Identity(n, n), Bc;
    Eigen::JacobiSVD<Eigen::MatrixXcd> svd(pbh);
    // Rank tolerance relative to the largest singular value, scaled like Eigen's default.
    const double smax = svd.singularValues()(0);
    const double smin = svd.singularValues()(n - 1);
    if (smin <= 1e-10 * std::max(1.0, smax)) {
      std::ostringstream msg;
      msg << "(A, B) is not stabilisable: eigenvalue " << z.real() << (z.imag() < 0 ? " - " : " + ")
          << std::abs(z.imag()) << "i of A (|z| = " << std::abs(z) << ") is not reachable from B";
      return msg.str();
    }
  }
  return "";
}

Eigen::MatrixXd lqr_gain(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& R,
                         const Eigen::MatrixXd& S) {
  const Eigen::MatrixXd BtS = B.transpose() * S;
  return (BtS * B + R).ldlt().solve(BtS * A);
}

double dare_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R, const Eigen::MatrixXd& S) {
  const Eigen::MatrixXd BtSA = B.transpose() * S * A;
  const Eigen::MatrixXd M = B.transpose() * S * B + R;
  const Eigen::MatrixXd res = A.transpose() * S * A - S - BtSA.transpose() * M.ldlt().solve(BtSA) + Q;
  return res.norm() / std::max({1.0, S.norm(), Q.norm()});
}

DareSolution solve_dare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                        const Eigen::MatrixXd& R, const DareOptions& options) {
  check_inputs(A, B, Q, R);
  if (const std::string problem = stabilisability_problem(A, B); !problem.empty()) fail(problem);

  const auto n = A.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd Ak = A;
  Eigen::MatrixXd Gk = B * R.ldlt().solve(B.transpose());
  Eigen::MatrixXd Hk = Q;
  Gk = 0.5 * (Gk + Gk.transpose());

  DareSolution out;
  bool converged = false;
  for (int k = 0; k < options.max_iterations; ++k) {
    // W = I + G H is invertible whenever G, H >= 0 (its eigenvalues are 1 + eig(G H) >= 1).
    const Eigen::PartialPivLU<Eigen::MatrixXd> W(I + Gk * Hk);
    const Eigen::MatrixXd WinvA = W.solve(Ak);            // W^-1 A_k
    const Eigen::MatrixXd WinvG = W.solve(Gk);            // W^-1 G_k
    const Eigen::MatrixXd HWinvA = Hk * WinvA;            // H_k W^-1 A_k
    Eigen::MatrixXd H_next = Hk + Ak.transpose() * HWinvA;
    Eigen::MatrixXd G_next = Gk + Ak * WinvG * Ak.transpose();
    Ak = Ak * WinvA;
    // Symmetrise: the iterates are symmetric in exact arithmetic; round-off otherwise accumulates.
    H_next = 0.5 * (H_next + H_next.transpose());
    G_next = 0.5 * (G_next + G_next.transpose());
    const double change = (H_next - Hk).norm();
    Hk = std::move(H_next);
    Gk = std::move(G_next);
    out.iterations = k + 1;
    if (!Hk.allFinite()) fail("the doubling iteration diverged (non-finite S)");
    if (change <= options.tolerance * std::max(1.0, Hk.norm())) {
      converged = true;
      break;
    }
  }
  if (!converged) {
    fail("no convergence in " + std::to_string(options.max_iterations) +
         " doubling steps: no stabilising solution (is a mode of A on the unit circle unobservable "
         "through Q?)");
  }
  out.S = Hk;
  out.K = lqr_gain(A, B, R, out.S);
  const double rho = spectral_radius(A - B * out.K);
  if (!(rho < 1.0)) {
    std::ostringstream msg;
    msg << "the solution does not stabilise the system (spectral radius of A - B K = " << rho << ")";
    fail(msg.str());
  }
  out.residual = dare_residual(A, B, Q, R, out.S);
  return out;
}

DiscreteLinearSystem zoh_discretize(const Eigen::MatrixXd& Ac, const Eigen::MatrixXd& Bc, double dt_s) {
  const auto n = Ac.rows();
  if (n < 1 || Ac.cols() != n) throw RiccatiError("zoh_discretize: A: expected a square matrix, got " + shape(Ac));
  if (Bc.rows() != n || Bc.cols() < 1)
    throw RiccatiError("zoh_discretize: B: expected " + std::to_string(n) + " x m, got " + shape(Bc));
  if (!Ac.allFinite() || !Bc.allFinite()) throw RiccatiError("zoh_discretize: entries must be finite");
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) throw RiccatiError("zoh_discretize: dt must be finite and > 0");
  const auto m = Bc.cols();
  Eigen::MatrixXd block = Eigen::MatrixXd::Zero(n + m, n + m);
  block.topLeftCorner(n, n) = Ac * dt_s;
  block.topRightCorner(n, m) = Bc * dt_s;
  const Eigen::MatrixXd e = block.exp();
  return {e.topLeftCorner(n, n), e.topRightCorner(n, m)};
}

}  // namespace trackbench
