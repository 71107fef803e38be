// Every outcome that is not "solved": the right status with a message, never an exception or a hang.
#include <gtest/gtest.h>

#include <chrono>
#include <limits>

#include "solvers/dense_qp.h"

namespace trackbench::solvers {
namespace {

const double kInfinity = std::numeric_limits<double>::infinity();

QpProblem box_problem(int n) {
  QpProblem q;
  q.H = Eigen::MatrixXd::Identity(n, n);
  q.g = Eigen::VectorXd::Ones(n);
  q.A = Eigen::MatrixXd::Ones(1, n);
  q.l = Eigen::VectorXd::Constant(1, -1.0);
  q.u = Eigen::VectorXd::Constant(1, 1.0);
  q.lb = Eigen::VectorXd::Constant(n, -2.0);
  q.ub = Eigen::VectorXd::Constant(n, 2.0);
  return q;
}

// l > u hidden by a transform: x1 + x2 <= 1 with x1 >= 1 and x2 >= 0.5 (rows and bounds each
// consistent alone, together empty). A certificate: y = 1 on the row, z = (-1, -1) on the bounds:
// A'y + z = 0 and support 1*1 + (1)(-1) + (0.5)(-1) = -0.5 < 0.
TEST(QpStatus, ReportsInfeasibleWhenBoundsAndARowContradict) {
  QpProblem q;
  q.H = Eigen::MatrixXd::Identity(2, 2);
  q.g = Eigen::VectorXd::Zero(2);
  q.A = Eigen::MatrixXd::Ones(1, 2);
  q.l = Eigen::VectorXd::Constant(1, -kInfinity);
  q.u = Eigen::VectorXd::Constant(1, 1.0);
  q.lb = Eigen::Vector2d(1.0, 0.5);
  q.ub = Eigen::Vector2d(kInfinity, kInfinity);
  const QpResult r = solve_qp(q);
  EXPECT_EQ(r.status, QpStatus::infeasible) << r.message;
  EXPECT_FALSE(r.message.empty());
  EXPECT_LT(r.ipm_iterations, 100);
}

// Contradictory equalities: x1 + x2 = 1 and 2 x1 + 2 x2 = 3.
TEST(QpStatus, ReportsInfeasibleForContradictoryEqualities) {
  QpProblem q;
  q.H = Eigen::MatrixXd::Identity(3, 3);
  q.g = Eigen::VectorXd::Zero(3);
  q.A.resize(2, 3);
  q.A << 1, 1, 0, 2, 2, 0;
  q.l = Eigen::Vector2d(1, 3);
  q.u = q.l;
  const QpResult r = solve_qp(q);
  EXPECT_EQ(r.status, QpStatus::infeasible) << r.message;
}

// A rotated box that is empty: x1 - x2 in [2, 3] and x1 + x2 in [0, 1] with x in [-0.5, 0.5]^2
// (then x1 - x2 <= 1 < 2).
TEST(QpStatus, ReportsInfeasibleForAnEmptyRotatedBox) {
  QpProblem q;
  q.H = Eigen::MatrixXd::Identity(2, 2);
  q.g = Eigen::Vector2d(1, -1);
  q.A.resize(2, 2);
  q.A << 1, -1, 1, 1;
  q.l = Eigen::Vector2d(2, 0);
  q.u = Eigen::Vector2d(3, 1);
  q.lb = Eigen::Vector2d(-0.5, -0.5);
  q.ub = Eigen::Vector2d(0.5, 0.5);
  const QpResult r = solve_qp(q);
  EXPECT_EQ(r.status, QpStatus::infeasible) << r.message;
}

// H = diag(1, -1): indefinite, refused before any iteration.
TEST(QpStatus, ReportsNonConvexForAnIndefiniteHessian) {
  QpProblem q = box_problem(2);
  q.H(1, 1) = -1.0;
  const QpResult r = solve_qp(q);
  EXPECT_EQ(r.status, QpStatus::non_convex) << r.message;
  EXPECT_NE(r.message.find("eigenvalue"), std::string::npos) << r.message;
  EXPECT_EQ(r.iterations, 0);
}

// H = 0 (a linear program), g = (-1, 0), x2 boxed, x1 only x1 >= 0: unbounded along (1, 0).
TEST(QpStatus, ReportsUnboundedForASemidefiniteProblemWithADescentRay) {
  QpProblem q;
  q.H = Eigen::MatrixXd::Zero(2, 2);
  q.g = Eigen::Vector2d(-1, 0);
  q.A.resize(0, 2);
  q.lb = Eigen::Vector2d(0, -1);
  q.ub = Eigen::Vector2d(kInfinity, 1);
  const QpResult r = solve_qp(q);
  EXPECT_EQ(r.status, QpStatus::unbounded) << r.message;
}

// No constraints at all and H = [1 1; 1 1] (PSD, null direction d = (1, -1)), g = (0, -1): g'd = 1,
// so -d is a descent ray H does not see.
TEST(QpStatus, ReportsUnboundedForAnUnconstrainedSingularHessian) {
  QpProblem q;
  q.H = Eigen::MatrixXd::Ones(2, 2);
  q.g = Eigen::Vector2d(0, -1);
  q.A.resize(0, 2);
  const QpResult r = solve_qp(q);
  EXPECT_EQ(r.status, QpStatus::unbounded) << r.message;
}

// Fixed variables (lb == ub) are equalities: min 1/2 |x|^2 - x1 - x2 with x2 fixed at 3 gives x = (1, 3).
TEST(QpStatus, SolvesWithAFixedVariable) {
  QpProblem q;
  q.H = Eigen::MatrixXd::Identity(2, 2);
  q.g = Eigen::Vector2d(-1, -1);
  q.A.resize(0, 2);
  q.lb = Eigen::Vector2d(-kInfinity, 3);
  q.ub = Eigen::Vector2d(kInfinity, 3);
  const QpResult r = solve_qp(q);
  ASSERT_EQ(r.status, QpStatus::solved) << r.message;
  EXPECT_NEAR(r.x[0], 1.0, 1e-12);
  EXPECT_NEAR(r.x[1], 3.0, 1e-12);
  EXPECT_NEAR(r.z[1], -2.0, 1e-12);  // H x + g + z = 0: 3 - 1 + z = 0
}

// The same LP with x1 <= 3 is bounded: x = (3, anything in [-1, 1]); objective -3.
TEST(QpStatus, SolvesABoundedLinearProgram) {
  QpProblem q;
  q.H = Eigen::MatrixXd::Zero(2, 2);
  q.g = Eigen::Vector2d(-1, 0);
  q.A.resize(0, 2);
  q.lb = Eigen::Vector2d(0, -1);
  q.ub = Eigen::Vector2d(3, 1);
  const QpResult r = solve_qp(q);
  ASSERT_EQ(r.status, QpStatus::solved) << r.message;
  EXPECT_NEAR(r.objective, -3.0, 1e-9);
  EXPECT_LE(r.residuals.max_scaled(), 1e-8);
}

TEST(QpStatus, RefusesNonFiniteData) {
  for (int which = 0; which < 5; ++which) {
    QpProblem q = box_problem(3);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (which == 0) q.H(0, 1) = q.H(1, 0) = nan;
    if (which == 1) q.g[2] = kInfinity;
    if (which == 2) q.A(0, 0) = nan;
    if (which == 3) q.l[0] = nan;
    if (which == 4) q.lb[1] = kInfinity;  // a lower bound of +inf
    const QpResult r = solve_qp(q);
    EXPECT_EQ(r.status, QpStatus::bad_input) << which << ": " << r.message;
    EXPECT_FALSE(r.message.empty());
  }
}

TEST(QpStatus, RefusesLowerBoundsAboveUpperBounds) {
  QpProblem q = box_problem(3);
  q.l[0] = 2.0;  // > u = 1
  QpResult r = solve_qp(q);
  EXPECT_EQ(r.status, QpStatus::bad_input);
  EXPECT_NE(r.message.find("l/u row 0"), std::string::npos) << r.message;
  q = box_problem(3);
  q.lb[2] = 3.0;  // > ub = 2
  r = solve_qp(q);
  EXPECT_EQ(r.status, QpStatus::bad_input);
  EXPECT_NE(r.message.find("lb/ub row 2"), std::string::npos) << r.message;
}

TEST(QpStatus, RefusesANonSymmetricHessian) {
  QpProblem q = box_problem(3);
  q.H(0, 2) = 0.5;
  const QpResult r = solve_qp(q);
  EXPECT_EQ(r.status, QpStatus::bad_input);
  EXPECT_NE(r.message.find("symmetric"), std::string::npos) << r.message;
}

TEST(QpStatus, RefusesWrongSizes) {
  std::vector<QpProblem> bad(6, box_problem(3));
  bad[0].H.resize(3, 2);
  bad[1].g.resize(2);
  bad[2].A.resize(1, 4);
  bad[3].u.resize(2);
  bad[4].lb.resize(2);
  bad[5].H.resize(0, 0);
  for (size_t i = 0; i < bad.size(); ++i) {
    const QpResult r = solve_qp(bad[i]);
    EXPECT_EQ(r.status, QpStatus::bad_input) << i << ": " << r.message;
    EXPECT_FALSE(r.message.empty());
  }
}

// A budget of 2 interior point iterations on a problem that needs more: iteration_limit, with
// the last iterate returned, and quickly.
TEST(QpStatus, RespectsTheIterationLimit) {
  QpProblem q = box_problem(10);
  q.g = Eigen::VectorXd::LinSpaced(10, -5, 5);
  QpSettings s;
  s.max_iterations = 2;
  s.polish = false;
  const auto start = std::chrono::steady_clock::now();
  const QpResult r = solve_qp(q, s);
  EXPECT_EQ(r.status, QpStatus::iteration_limit) << r.message;
  EXPECT_EQ(r.ipm_iterations, 2);
  EXPECT_EQ(r.x.size(), 10);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
}

// Equality-constrained only: one Newton step. min 1/2 |x|^2 s.t. x1 + x2 = 2: x = (1, 1), y = -1
// (H x + A'y = (1, 1) + y (1, 1) = 0).
TEST(QpStatus, SolvesAnEqualityConstrainedProblemInOneStep) {
  QpProblem q;
  q.H = Eigen::MatrixXd::Identity(2, 2);
  q.g = Eigen::VectorXd::Zero(2);
  q.A = Eigen::MatrixXd::Ones(1, 2);
  q.l = Eigen::VectorXd::Constant(1, 2.0);
  q.u = q.l;
  const QpResult r = solve_qp(q);
  ASSERT_EQ(r.status, QpStatus::solved) << r.message;
  EXPECT_NEAR(r.x[0], 1.0, 1e-12);
  EXPECT_NEAR(r.x[1], 1.0, 1e-12);
  EXPECT_NEAR(r.y[0], -1.0, 1e-12);
  EXPECT_LE(r.ipm_iterations, 2);
}

// Unconstrained: x = -H^-1 g.
TEST(QpStatus, SolvesAnUnconstrainedProblem) {
  QpProblem q;
  q.H = Eigen::Matrix2d(Eigen::Vector2d(2, 4).asDiagonal());
  q.g = Eigen::Vector2d(-2, 8);
  q.A.resize(0, 2);
  const QpResult r = solve_qp(q);
  ASSERT_EQ(r.status, QpStatus::solved) << r.message;
  EXPECT_NEAR(r.x[0], 1.0, 1e-12);
  EXPECT_NEAR(r.x[1], -2.0, 1e-12);
}

TEST(QpStatus, StatusNamesAreDistinct) {
  const QpStatus all[] = {QpStatus::solved, QpStatus::infeasible, QpStatus::unbounded,
                          QpStatus::non_convex, QpStatus::iteration_limit, QpStatus::bad_input};
  for (const QpStatus a : all)
    for (const QpStatus b : all)
      if (a != b) {
        EXPECT_STRNE(to_string(a), to_string(b));
      }
}

}  // namespace
}  // namespace trackbench::solvers
