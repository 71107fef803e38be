// A small dense convex QP solver (issue 22 item 2), for the condensed MPC of the controllers.
//
//     minimise    1/2 x' H x + g' x
//     subject to  l  <= A x <= u        (m rows; l_i == u_i is an equality; +-inf allowed)
//                 lb <=  x  <= ub       (n bounds; the same rules)
//
// H symmetric positive semi-definite, all matrices dense (Eigen), n and m up to a few hundred.
//
// Method (docs/solver.md): a primal-dual interior point method with Mehrotra's predictor-corrector
// on the normal equations (H + C' D C) dx = r, C = [A; I], with the equalities eliminated through
// their Schur complement; then a polish: the equality-constrained QP on the active set the
// interior point found is solved exactly (one KKT solve, iterative refinement), verified and kept
// when it satisfies the KKT conditions better. A warm start (the previous x, y, z) is used the
// other way round: its active set is solved exactly first and corrected by primal-dual active-set
// steps; only if that does not converge does the interior point run.
//
// Sign convention of the duals (the Lagrangian is f(x) + y'(A x) + z'x, as OSQP's):
//     H x + g + A' y + z = 0,
//     y_i > 0 only where A_i x = u_i (upper bound active), y_i < 0 only where A_i x = l_i,
//     y_i = 0 where the row is inactive; an equality row's y_i has either sign. z likewise for x.
//
// Nothing throws out of solve(): every outcome is a QpStatus with a message.
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <string>

namespace trackbench::solvers {

// The problem. Infinite bounds are +-std::numeric_limits<double>::infinity() (or any value whose
// magnitude is at least QpSettings::infinity). Empty lb/ub mean no bounds (all infinite).
struct QpProblem {
  Eigen::MatrixXd H;   // n x n, symmetric PSD
  Eigen::VectorXd g;   // n
  Eigen::MatrixXd A;   // m x n (m may be 0)
  Eigen::VectorXd l;   // m
  Eigen::VectorXd u;   // m
  Eigen::VectorXd lb;  // n, or empty
  Eigen::VectorXd ub;  // n, or empty
};

enum class QpStatus {
  solved,           // the KKT residuals (scaled, below) are within QpSettings::tolerance
  infeasible,       // a certificate y with A'y + z ~ 0 and support(y, z) < 0 was found
  unbounded,        // H PSD and a ray d with H d ~ 0, g'd < 0, feasible direction
  non_convex,       // H has an eigenvalue below -tolerance * scale: not a convex QP
  iteration_limit,  // neither of the above within max_iterations; x is the last iterate
  bad_input,        // wrong sizes, NaN or infinite data, l > u, lb > ub, H not symmetric
};
const char* to_string(QpStatus status);

struct QpSettings {
  double tolerance = 1e-9;                 // on the scaled KKT residuals (docs/solver.md)
  double infeasibility_tolerance = 1e-9;   // on the scaled infeasibility / unboundedness certificates
  int max_iterations = 100;                // interior point iterations
  int max_active_set_iterations = 20;      // exact active-set solves (warm start and polish)
  bool polish = true;                      // solve the active set exactly after the interior point
  double infinity = 1e20;                  // |bound| >= this counts as infinite
  double symmetry_tolerance = 1e-10;       // |H - H'| <= this * (1 + max|H|)
};

// The KKT residuals of a candidate (x, y, z), all infinity norms:
//   primal:          the largest violation of l <= A x <= u and lb <= x <= ub;
//   dual:            |H x + g + A' y + z|;
//   complementarity: the largest |y_i| * (distance of A_i x to the bound its sign says is active),
//                    and the same for z; a positive y_i against an infinite u_i (or negative
//                    against an infinite l_i) is a sign error and gives +inf.
// The *_scaled values divide by the size of the terms whose difference the residual is, so that
// 1e-9 means nine digits of cancellation whatever the problem's units:
//   primal / (1 + max(|A x|, |x|)),
//   dual / (1 + max(|H x|, |g|, |A' y|, |z|)),
//   complementarity / (1 + max(|y|, |z|) * max(|A x|, |x|)).
struct KktResiduals {
  double primal = 0;
  double dual = 0;
  double complementarity = 0;
  double primal_scaled = 0;
  double dual_scaled = 0;
  double complementarity_scaled = 0;
  double max_scaled() const;
};
// y may be empty when m == 0, z empty means zero. Sizes must match the problem's (not checked
// beyond asserts: the tests and the solver call it on validated data).
KktResiduals kkt_residuals(const QpProblem& problem, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                           const Eigen::VectorXd& z);

double objective(const QpProblem& problem, const Eigen::VectorXd& x);

// A warm start: the previous solution (shifted, for MPC). y and z, when given, name the active set
// by their signs (y_i > 0: upper active, < 0: lower active, 0: inactive); when they are empty the
// active set is the rows where x is on a bound. Sizes that do not match are ignored (a cold start).
struct QpWarmStart {
  Eigen::VectorXd x;
  Eigen::VectorXd y;
  Eigen::VectorXd z;
};

struct QpResult {
  QpStatus status = QpStatus::bad_input;
  std::string message;
  Eigen::VectorXd x;  // n
  Eigen::VectorXd y;  // m, duals of l <= A x <= u
  Eigen::VectorXd z;  // n, duals of lb <= x <= ub
  double objective = 0;
  int iterations = 0;             // interior point iterations + active-set solves
  int ipm_iterations = 0;
  int active_set_iterations = 0;  // exact KKT solves (polish, or the warm start's)
  bool polished = false;          // x, y, z come from an exact active-set solve
  KktResiduals residuals;         // kkt_residuals(problem, x, y, z)
};

// A solver holds its settings and the workspace of its exact KKT solves, kept between solves (a
// warm-started MPC solve then allocates no large matrix; the interior point's matrices are set up
// per solve). The workspace changes no result: the same input gives the same bits whatever was
// solved before. Deterministic: no randomness, no threads. One solver per thread.
class DenseQpSolver {
 public:
  explicit DenseQpSolver(QpSettings settings = {});
  ~DenseQpSolver();
  DenseQpSolver(DenseQpSolver&&) noexcept;
  DenseQpSolver& operator=(DenseQpSolver&&) noexcept;
  const QpSettings& settings() const { return settings_; }

  QpResult solve(const QpProblem& problem);
  QpResult solve(const QpProblem& problem, const QpWarmStart& warm);

 private:
  struct Workspace;
  QpSettings settings_;
  std::unique_ptr<Workspace> workspace_;
};

// One-shot form.
QpResult solve_qp(const QpProblem& problem, const QpSettings& settings = {});

}  // namespace trackbench::solvers
