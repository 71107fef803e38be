// Warm starts on an MPC-like sequence: the unicycle's condensed QP (qp_mpc_problems.h) re-solved
// every tick as the error evolves, the previous solution shifted one step as the warm start.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "solvers/dense_qp.h"
#include "tests/solvers/qp_mpc_problems.h"

namespace trackbench::solvers {
namespace {

struct SequenceCounts {
  int cold = 0;
  int warm = 0;
  int warm_by_active_set = 0;
  int ticks = 0;
  int saturated_ticks = 0;
};

// 40 ticks from a large initial error (the first inputs saturate: bounds and rate rows active),
// the error advanced by the linear model with the applied first input and a small deterministic
// disturbance, so each QP differs a little from the last.
SequenceCounts run_sequence(int horizon) {
  testing::UnicycleMpc mpc;
  mpc.horizon = horizon;
  DenseQpSolver solver;
  Eigen::Vector3d e(0.6, -0.5, 0.4);
  Eigen::Vector2d u_prev = Eigen::Vector2d::Zero();
  QpResult previous;
  SequenceCounts c;
  for (int tick = 0; tick < 40; ++tick) {
    const QpProblem q = mpc.problem(e, u_prev);
    const QpResult cold = solver.solve(q);
    EXPECT_EQ(cold.status, QpStatus::solved) << "tick " << tick << ": " << cold.message;
    QpResult warm = cold;
    if (tick > 0) {
      warm = solver.solve(q, testing::shifted(previous));
      EXPECT_EQ(warm.status, QpStatus::solved) << "tick " << tick << ": " << warm.message;
      // H is positive definite: one minimiser, so both starts must find the same x.
      EXPECT_LE((warm.x - cold.x).lpNorm<Eigen::Infinity>(), 1e-7) << "tick " << tick;
      EXPECT_LE(warm.residuals.max_scaled(), 1e-8) << "tick " << tick;
      c.cold += cold.iterations;
      c.warm += warm.iterations;
      c.warm_by_active_set += warm.ipm_iterations == 0 ? 1 : 0;
      ++c.ticks;
    }
    const Eigen::VectorXd& u = warm.x;
    if ((u.array() <= q.lb.array() + 1e-9).any() || (u.array() >= q.ub.array() - 1e-9).any()) ++c.saturated_ticks;
    u_prev = u.head<2>();
    e = mpc.a() * e + mpc.b() * u_prev + 0.01 * Eigen::Vector3d(std::sin(0.7 * tick), std::cos(0.5 * tick), 0.0);
    previous = warm;
  }
  return c;
}

TEST(QpWarmStart, ShiftedWarmStartGivesTheSameSolutionInFewerIterations) {
  for (const int horizon : {10, 20, 40}) {
    const SequenceCounts c = run_sequence(horizon);
    std::printf("[qp] MPC horizon %d, %d ticks (%d with a saturated input): iterations cold %d (%.1f per solve), "
                "warm %d (%.1f per solve), %d warm solves needed no interior point\n",
                horizon, c.ticks, c.saturated_ticks, c.cold, double(c.cold) / c.ticks, c.warm,
                double(c.warm) / c.ticks, c.warm_by_active_set);
    EXPECT_LT(c.warm, c.cold) << "horizon " << horizon;
    EXPECT_GT(c.saturated_ticks, 0) << "the sequence should exercise active constraints";
  }
}

// A warm start that names a wrong active set (every bound at its upper side) still ends at the
// optimum: the active-set steps correct it, or the interior point takes over.
TEST(QpWarmStart, AWrongWarmStartStillFindsTheOptimum) {
  testing::UnicycleMpc mpc;
  const QpProblem q = mpc.problem(Eigen::Vector3d(0.3, 0.2, -0.1), Eigen::Vector2d::Zero());
  const QpResult cold = solve_qp(q);
  ASSERT_EQ(cold.status, QpStatus::solved) << cold.message;
  QpWarmStart wrong;
  wrong.x = q.ub;
  wrong.y = Eigen::VectorXd::Ones(q.A.rows());
  wrong.z = Eigen::VectorXd::Ones(q.H.rows());
  const QpResult r = DenseQpSolver().solve(q, wrong);
  ASSERT_EQ(r.status, QpStatus::solved) << r.message;
  EXPECT_LE((r.x - cold.x).lpNorm<Eigen::Infinity>(), 1e-7);
  // Sizes that do not match the problem: ignored, a cold start.
  QpWarmStart mismatched;
  mismatched.x = Eigen::VectorXd::Zero(3);
  const QpResult m = DenseQpSolver().solve(q, mismatched);
  ASSERT_EQ(m.status, QpStatus::solved) << m.message;
  EXPECT_EQ(m.iterations, cold.iterations);
  // A non-finite warm start: ignored too.
  QpWarmStart nan_start;
  nan_start.x = Eigen::VectorXd::Constant(q.H.rows(), std::numeric_limits<double>::quiet_NaN());
  const QpResult n = DenseQpSolver().solve(q, nan_start);
  ASSERT_EQ(n.status, QpStatus::solved) << n.message;
  EXPECT_EQ(n.iterations, cold.iterations);
}

// Warm-started from x alone (no duals): the active set is read off the bounds x sits on.
TEST(QpWarmStart, AWarmStartFromXAloneIsUsed) {
  testing::UnicycleMpc mpc;
  const QpProblem q = mpc.problem(Eigen::Vector3d(0.6, -0.5, 0.4), Eigen::Vector2d::Zero());
  const QpResult cold = solve_qp(q);
  ASSERT_EQ(cold.status, QpStatus::solved) << cold.message;
  QpWarmStart from_x;
  from_x.x = cold.x;
  const QpResult r = DenseQpSolver().solve(q, from_x);
  ASSERT_EQ(r.status, QpStatus::solved) << r.message;
  EXPECT_EQ(r.ipm_iterations, 0);
  EXPECT_LE((r.x - cold.x).lpNorm<Eigen::Infinity>(), 1e-9);
}

}  // namespace
}  // namespace trackbench::solvers
