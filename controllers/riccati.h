// Discrete-time LQR design: the discrete algebraic Riccati equation (DARE) and the zero-order-hold
// discretisation of a continuous linear system. Free functions on Eigen matrices, no state.
//
// The DARE for x(k+1) = A x(k) + B u(k) and the cost sum x'Qx + u'Ru (paper eq 25) is
//     S = A'SA - A'SB (B'SB + R)^-1 B'SA + Q,
// and the optimal law is u = -K x with K = (B'SB + R)^-1 B'SA (paper eq 28).
#pragma once

#include <Eigen/Dense>
#include <stdexcept>
#include <string>

namespace trackbench {

// Thrown for input the solver cannot or must not handle; the message names the offending matrix
// or mode ("solve_dare: (A, B) is not stabilisable: eigenvalue 1 + 0i of A (|z| = 1) is not
// reachable from B").
class RiccatiError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct DareSolution {
  Eigen::MatrixXd S;  // n x n, symmetric positive semi-definite, stabilising
  Eigen::MatrixXd K;  // m x n, u = -K x
  int iterations = 0;      // doubling steps taken
  double residual = 0.0;   // dare_residual() of S
};

struct DareOptions {
  int max_iterations = 100;  // doubling converges quadratically: ~10-30 steps in practice
  // Stop when the Frobenius-norm change of S is below tolerance * max(1, ||S||_F).
  double tolerance = 1e-14;
};

// Solves the DARE by the structure-preserving doubling algorithm (SDA; Chu, Fan, Lin, Wang,
// "Structure-preserving algorithms for periodic discrete-time algebraic Riccati equations",
// Int. J. Control 77(8), 2004):
//     A0 = A, G0 = B R^-1 B', H0 = Q,  W = I + G_k H_k,
//     A_{k+1} = A_k W^-1 A_k,  G_{k+1} = G_k + A_k W^-1 G_k A_k',  H_{k+1} = H_k + A_k' H_k W^-1 A_k,
// with H_k -> S. Requires R > 0 and Q = Q' >= 0. Throws RiccatiError on wrong sizes, non-finite
// entries, R not positive definite, Q not positive semi-definite, (A, B) not stabilisable, or no
// convergence to a stabilising solution (for example an unobservable mode of (Q, A) on the unit
// circle).
DareSolution solve_dare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                        const Eigen::MatrixXd& R, const DareOptions& options = {});

// K = (B'SB + R)^-1 B'SA.
Eigen::MatrixXd lqr_gain(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& R,
                         const Eigen::MatrixXd& S);

// Relative residual of the DARE:
//     || A'SA - S - A'SB (B'SB + R)^-1 B'SA + Q ||_F / max(1, ||S||_F, ||Q||_F).
// Relative, because the absolute residual of an exact solution grows with the size of S (round-off
// is relative to the largest term of the equation).
double dare_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R, const Eigen::MatrixXd& S);

// Empty string if every eigenvalue of A with |z| >= 1 is reachable from B (PBH test: rank
// [A - z I, B] = n), otherwise a description of the first unreachable mode.
std::string stabilisability_problem(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);

// Zero-order-hold discretisation of x' = Ac x + Bc u over dt:
//     [Ad Bd; 0 I] = exp([Ac Bc; 0 0] dt)   (Van Loan's block exponential).
struct DiscreteLinearSystem {
  Eigen::MatrixXd A;
  Eigen::MatrixXd B;
};
DiscreteLinearSystem zoh_discretize(const Eigen::MatrixXd& Ac, const Eigen::MatrixXd& Bc, double dt_s);

// Spectral radius max |eig(M)|.
double spectral_radius(const Eigen::MatrixXd& M);

}  // namespace trackbench
