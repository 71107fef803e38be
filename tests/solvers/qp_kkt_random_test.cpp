// 1,000 random feasible convex QPs with a known optimum (qp_random_problems.h), each solved to a
// KKT check through the public kkt_residuals(), and the objective against the constructed optimum.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "solvers/dense_qp.h"
#include "tests/solvers/qp_random_problems.h"

namespace trackbench::solvers {
namespace {

// The bar: each scaled residual (dense_qp.h: the residual over the size of the terms it is the
// difference of) below 1e-8, and |f - f*| <= 1e-8 max(1, |f*|). The solver's own target is 1e-9,
// so the bar is ten times the residual it aims for.
constexpr double kKktBar = 1e-8;
constexpr double kObjectiveBar = 1e-8;

TEST(QpRandomKkt, ThousandRandomFeasibleProblemsMeetTheKktCheckAndTheKnownOptimum) {
  std::mt19937_64 rng(20261221);
  DenseQpSolver solver;
  double worst_primal = 0, worst_dual = 0, worst_comp = 0, worst_objective = 0;
  int max_iterations = 0, total_iterations = 0, polished = 0, semidefinite = 0, equalities = 0, active = 0;
  for (int t = 0; t < 1000; ++t) {
    const testing::KnownQp k = testing::random_known_qp(rng);
    const QpResult r = solver.solve(k.problem);
    ASSERT_EQ(r.status, QpStatus::solved) << "problem " << t << ": " << r.message;
    // The residuals the result carries are the public function's, recomputed here.
    const KktResiduals res = kkt_residuals(k.problem, r.x, r.y, r.z);
    EXPECT_EQ(res.primal, r.residuals.primal);
    EXPECT_LE(res.primal_scaled, kKktBar) << "problem " << t;
    EXPECT_LE(res.dual_scaled, kKktBar) << "problem " << t;
    EXPECT_LE(res.complementarity_scaled, kKktBar) << "problem " << t;
    const double df = std::abs(r.objective - k.f_star) / std::max(1.0, std::abs(k.f_star));
    EXPECT_LE(df, kObjectiveBar) << "problem " << t << ": f = " << r.objective << ", f* = " << k.f_star;
    worst_primal = std::max(worst_primal, res.primal_scaled);
    worst_dual = std::max(worst_dual, res.dual_scaled);
    worst_comp = std::max(worst_comp, res.complementarity_scaled);
    worst_objective = std::max(worst_objective, df);
    max_iterations = std::max(max_iterations, r.iterations);
    total_iterations += r.iterations;
    polished += r.polished ? 1 : 0;
    semidefinite += (Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(k.problem.H).eigenvalues().minCoeff() < 1e-9) ? 1 : 0;
    equalities += k.n_equalities;
    active += k.n_active;
  }
  std::printf("[qp] 1000 random QPs (%d semi-definite H, %d equalities, %d active rows in all): largest scaled "
              "residuals primal %.2e dual %.2e complementarity %.2e, objective %.2e; iterations mean %.1f max %d; "
              "%d polished\n",
              semidefinite, equalities, active, worst_primal, worst_dual, worst_comp, worst_objective,
              total_iterations / 1000.0, max_iterations, polished);
}

// The same problems are solved to the same bits twice: no randomness, no threads, no state kept.
TEST(QpRandomKkt, SolvesAreDeterministic) {
  std::mt19937_64 rng(7);
  DenseQpSolver solver;
  for (int t = 0; t < 50; ++t) {
    const testing::KnownQp k = testing::random_known_qp(rng);
    const QpResult a = solver.solve(k.problem);
    const QpResult b = solve_qp(k.problem);
    ASSERT_EQ(a.iterations, b.iterations);
    for (Eigen::Index j = 0; j < a.x.size(); ++j) ASSERT_EQ(a.x[j], b.x[j]);
  }
}

// kkt_residuals itself, on a hand-made point: min 1/2 x^2 - 2x s.t. x <= 1. The optimum x = 1 has
// z = -(H x + g) = -(1 - 2) = 1 > 0 (upper bound active, the documented sign).
TEST(QpRandomKkt, KktResidualsOfAHandSolvedProblem) {
  QpProblem q;
  q.H = Eigen::MatrixXd::Identity(1, 1);
  q.g = Eigen::VectorXd::Constant(1, -2.0);
  q.A.resize(0, 1);
  q.ub = Eigen::VectorXd::Constant(1, 1.0);
  q.lb = Eigen::VectorXd::Constant(1, -std::numeric_limits<double>::infinity());
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(1, 1.0);
  const KktResiduals ok = kkt_residuals(q, x, Eigen::VectorXd(), Eigen::VectorXd::Constant(1, 1.0));
  EXPECT_EQ(ok.primal, 0.0);
  EXPECT_EQ(ok.dual, 0.0);
  EXPECT_EQ(ok.complementarity, 0.0);
  // The wrong sign (lower bound active, but lb = -inf): a sign error, infinite complementarity.
  const KktResiduals wrong = kkt_residuals(q, x, Eigen::VectorXd(), Eigen::VectorXd::Constant(1, -1.0));
  EXPECT_TRUE(std::isinf(wrong.complementarity));
  // x = 1.5: violates x <= 1 by 0.5; z = 0.5 makes the gradient 1.5 - 2 + 0.5 = 0, and
  // complementarity is 0.5 * |1 - 1.5| = 0.25.
  const KktResiduals off = kkt_residuals(q, Eigen::VectorXd::Constant(1, 1.5), Eigen::VectorXd(), Eigen::VectorXd::Constant(1, 0.5));
  EXPECT_DOUBLE_EQ(off.primal, 0.5);
  EXPECT_DOUBLE_EQ(off.dual, 0.0);
  EXPECT_DOUBLE_EQ(off.complementarity, 0.25);
  const QpResult r = solve_qp(q);
  ASSERT_EQ(r.status, QpStatus::solved) << r.message;
  EXPECT_NEAR(r.x[0], 1.0, 1e-12);
  EXPECT_NEAR(r.z[0], 1.0, 1e-12);
}

}  // namespace
}  // namespace trackbench::solvers
