// The solver against Ipopt (3.11, Debian's coinor-libipopt-dev) as an independent reference: 50 of
// the random problems (strictly convex, so x is unique) and the condensed unicycle MPC QP of
// horizons 10, 20 and 40 from a saturating error. Same objective to 1e-7 relative, same x to 1e-6.
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <gtest/gtest.h>

#include <cstdio>

#include "solvers/dense_qp.h"
#include "tests/solvers/qp_mpc_problems.h"
#include "tests/solvers/qp_random_problems.h"

namespace trackbench::solvers {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// The QP as an Ipopt NLP: variables x with bounds lb, ub; constraints g(x) = A x with bounds l, u
// (l == u an equality); Hessian of the Lagrangian obj_factor * H (constant), lower triangle.
class QpAsNlp : public Ipopt::TNLP {
 public:
  explicit QpAsNlp(const QpProblem& q) : q_(q) {}
  Eigen::VectorXd x;
  double f = 0;
  Ipopt::SolverReturn status = Ipopt::INTERNAL_ERROR;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = static_cast<Index>(q_.H.rows());
    m = static_cast<Index>(q_.A.rows());
    nnz_jac_g = n * m;
    nnz_h_lag = n * (n + 1) / 2;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index j = 0; j < n; ++j) {
      x_l[j] = q_.lb.size() ? clip(q_.lb[j]) : -1e19;
      x_u[j] = q_.ub.size() ? clip(q_.ub[j]) : 1e19;
    }
    for (Index i = 0; i < m; ++i) {
      g_l[i] = clip(q_.l[i]);
      g_u[i] = clip(q_.u[i]);
    }
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x0, bool, Number*, Number*, Index, bool, Number*) override {
    if (init_x)
      for (Index j = 0; j < n; ++j) x0[j] = 0.0;
    return true;
  }
  bool eval_f(Index n, const Number* xv, bool, Number& value) override {
    value = objective(q_, Eigen::Map<const Eigen::VectorXd>(xv, n));
    return true;
  }
  bool eval_grad_f(Index n, const Number* xv, bool, Number* grad) override {
    Eigen::Map<Eigen::VectorXd>(grad, n) = q_.H * Eigen::Map<const Eigen::VectorXd>(xv, n) + q_.g;
    return true;
  }
  bool eval_g(Index n, const Number* xv, bool, Index m, Number* gv) override {
    if (m > 0) Eigen::Map<Eigen::VectorXd>(gv, m) = q_.A * Eigen::Map<const Eigen::VectorXd>(xv, n);
    return true;
  }
  bool eval_jac_g(Index n, const Number*, bool, Index m, Index, Index* row, Index* col, Number* values) override {
    Index k = 0;
    for (Index i = 0; i < m; ++i)
      for (Index j = 0; j < n; ++j, ++k) {
        if (values) {
          values[k] = q_.A(i, j);
        } else {
          row[k] = i;
          col[k] = j;
        }
      }
    return true;
  }
  bool eval_h(Index n, const Number*, bool, Number obj_factor, Index, const Number*, bool, Index, Index* row,
              Index* col, Number* values) override {
    Index k = 0;
    for (Index i = 0; i < n; ++i)
      for (Index j = 0; j <= i; ++j, ++k) {
        if (values) {
          values[k] = obj_factor * q_.H(i, j);
        } else {
          row[k] = i;
          col[k] = j;
        }
      }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn s, Index n, const Number* xv, const Number*, const Number*, Index,
                         const Number*, const Number*, Number value, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    status = s;
    x = Eigen::Map<const Eigen::VectorXd>(xv, n);
    f = value;
  }

 private:
  static double clip(double v) { return std::max(-1e19, std::min(1e19, v)); }
  const QpProblem& q_;
};

struct IpoptAnswer {
  bool ok = false;
  Eigen::VectorXd x;
  double f = 0;
};

IpoptAnswer ipopt_solve(const QpProblem& q) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetNumericValue("tol", 1e-12);
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("hessian_constant", "yes");
  app->Options()->SetStringValue("jac_c_constant", "yes");
  app->Options()->SetStringValue("jac_d_constant", "yes");
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  // Ipopt relaxes every bound by 1e-8 (relative) by default; the reference must keep them exact.
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  app->Options()->SetIntegerValue("max_iter", 3000);
  IpoptAnswer a;
  if (app->Initialize() != Ipopt::Solve_Succeeded) return a;
  Ipopt::SmartPtr<QpAsNlp> nlp = new QpAsNlp(q);
  const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
  a.ok = st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level;
  a.x = nlp->x;
  a.f = nlp->f;
  return a;
}

struct Worst {
  double objective = 0;
  double x = 0;
  // At the problem with the largest x difference: Ipopt's primal violation (scaled) and how much
  // higher Ipopt's objective is than ours (positive: ours is the better point).
  double ipopt_violation = 0;
  double ipopt_excess = 0;
};

void compare(const QpProblem& q, const std::string& name, Worst& worst) {
  const QpResult r = solve_qp(q);
  ASSERT_EQ(r.status, QpStatus::solved) << name << ": " << r.message;
  const IpoptAnswer ref = ipopt_solve(q);
  ASSERT_TRUE(ref.ok) << name << ": Ipopt did not converge";
  const double df = std::abs(r.objective - ref.f) / std::max(1.0, std::abs(ref.f));
  const double dx = (r.x - ref.x).lpNorm<Eigen::Infinity>() / std::max(1.0, ref.x.lpNorm<Eigen::Infinity>());
  EXPECT_LE(df, 1e-7) << name << ": f = " << r.objective << ", Ipopt " << ref.f;
  EXPECT_LE(dx, 1e-6) << name;
  worst.objective = std::max(worst.objective, df);
  if (dx > worst.x) {
    worst.x = dx;
    worst.ipopt_violation = kkt_residuals(q, ref.x, Eigen::VectorXd(), Eigen::VectorXd()).primal_scaled;
    worst.ipopt_excess = objective(q, ref.x) - r.objective;
  }
}

TEST(QpIpopt, FiftyRandomStrictlyConvexProblemsAgreeWithIpopt) {
  std::mt19937_64 rng(424242);
  testing::RandomQpOptions o;
  o.allow_semidefinite = false;
  Worst worst;
  for (int t = 0; t < 50; ++t) compare(testing::random_known_qp(rng, o).problem, "random " + std::to_string(t), worst);
  std::printf("[qp] 50 random QPs against Ipopt: largest relative differences objective %.2e, x %.2e (there "
              "Ipopt's x violates the constraints by %.1e scaled, its objective is %.1e above ours)\n",
              worst.objective, worst.x, worst.ipopt_violation, worst.ipopt_excess);
}

TEST(QpIpopt, CondensedUnicycleMpcAgreesWithIpopt) {
  Worst worst;
  for (const int horizon : {10, 20, 40}) {
    testing::UnicycleMpc mpc;
    mpc.horizon = horizon;
    compare(mpc.problem(Eigen::Vector3d(0.6, -0.5, 0.4), Eigen::Vector2d(0.1, -0.2)), "mpc N=" + std::to_string(horizon),
            worst);
    compare(mpc.problem(Eigen::Vector3d(0.05, 0.02, -0.01), Eigen::Vector2d::Zero()), "mpc small N=" + std::to_string(horizon),
            worst);
  }
  std::printf("[qp] condensed MPC (N = 10, 20, 40) against Ipopt: largest relative differences objective %.2e, x %.2e\n",
              worst.objective, worst.x);
}

}  // namespace
}  // namespace trackbench::solvers
