// nmpc's Gauss-Newton SQP, iterated to convergence at a fixed observation, against Ipopt (Debian's
// coinor-libipopt-dev, test-only) on the same optimal control problem in its multiple-shooting form:
// variables the wheel speeds W_k and the states X_1..X_N, the exact arc as equality constraints,
// the speed limits as bounds and the rate limits as rows; Ipopt with a limited-memory Hessian and
// tol 1e-11. The arc and its Jacobians (mpc::arc_step) are checked on their own in nmpc_test.cpp
// (closed form, central differences); what is compared here is the optimum the condensing, the
// Gauss-Newton steps and the QP solver converge to. Asserted: the same inputs to 1e-6 rad/s and
// the same objective to 1e-9 relative, at three states (no limit active; both limits active).
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "controllers/mpc_common.h"
#include "controllers/nmpc.h"
#include "core/kinematics.h"
#include "core/trajectory.h"
#include "mpc_harness.h"

namespace trackbench {
namespace {

using Ipopt::Index;
using Ipopt::Number;

struct Ocp {
  int N = 10;
  double dt = 0.02;
  Eigen::Vector3d x0;
  std::vector<ReferenceSample> refs;  // r_0 .. r_N
  std::vector<Twist2> ff;             // N stage feedforwards
  Eigen::Matrix3d Q, Qf;
  Eigen::Matrix2d R, T;               // T: twist from wheel speeds
  mpc::Limits limits;
  Eigen::Vector2d w_prev;
};

class OcpAsNlp : public Ipopt::TNLP {
 public:
  explicit OcpAsNlp(const Ocp& o) : o_(o) {}
  Eigen::VectorXd z;
  double f = 0;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = 5 * o_.N;
    m = 5 * o_.N;
    nnz_jac_g = n * m;
    nnz_h_lag = 0;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    const double wm = std::min(o_.limits.max_wheel_speed_radps, 1e19);
    for (Index j = 0; j < n; ++j) {
      const bool input = j < 2 * o_.N;
      x_l[j] = input ? -wm : -1e19;
      x_u[j] = input ? wm : 1e19;
    }
    const double step = std::min(o_.limits.max_wheel_accel_radps2 * o_.dt, 1e19);
    for (Index i = 0; i < m; ++i) {
      if (i < 3 * o_.N) {
        g_l[i] = g_u[i] = 0.0;
      } else {
        const Index r = i - 3 * o_.N;
        const double prev = r < 2 ? o_.w_prev(r) : 0.0;
        g_l[i] = prev - step;
        g_u[i] = prev + step;
      }
    }
    return true;
  }
  bool get_starting_point(Index n, bool, Number* x0, bool, Number*, Number*, Index, bool, Number*) override {
    // The feedforward simulated from x_0, as the SQP starts.
    Eigen::Map<Eigen::VectorXd> zz(x0, n);
    Eigen::Vector3d x = o_.x0;
    const Eigen::Matrix2d M = o_.T.inverse();
    for (int k = 0; k < o_.N; ++k) {
      const Eigen::Vector2d w = mpc::clip_speed(M * Eigen::Vector2d(o_.ff[k].v, o_.ff[k].omega), o_.limits);
      zz.segment<2>(2 * k) = w;
      x = mpc::arc_step(x, o_.T * w, o_.dt).next;
      zz.segment<3>(2 * o_.N + 3 * k) = x;
    }
    return true;
  }
  Eigen::Vector3d error(const Eigen::Vector3d& x, int k) const {  // e(X_k, r_k), k = 1..N
    const Pose2& r = o_.refs[k].pose;
    return mpc::reference_frame_error({x(0), x(1), x(2)}, r);
  }
  Eigen::Matrix3d error_jacobian(int k) const {
    const double c = std::cos(o_.refs[k].pose.theta), s = std::sin(o_.refs[k].pose.theta);
    Eigen::Matrix3d E;
    E << c, s, 0, -s, c, 0, 0, 0, 1;
    return E;
  }
  bool eval_f(Index n, const Number* zv, bool, Number& value) override {
    const Eigen::Map<const Eigen::VectorXd> zz(zv, n);
    value = 0.0;
    for (int k = 0; k < o_.N; ++k) {
      const Eigen::Vector2d du = o_.T * zz.segment<2>(2 * k) - Eigen::Vector2d(o_.ff[k].v, o_.ff[k].omega);
      const Eigen::Vector3d e = error(zz.segment<3>(2 * o_.N + 3 * k), k + 1);
      value += du.dot(o_.R * du) + e.dot((k == o_.N - 1 ? o_.Qf : o_.Q) * e);
    }
    return true;
  }
  bool eval_grad_f(Index n, const Number* zv, bool, Number* grad) override {
    const Eigen::Map<const Eigen::VectorXd> zz(zv, n);
    Eigen::Map<Eigen::VectorXd> g(grad, n);
    for (int k = 0; k < o_.N; ++k) {
      const Eigen::Vector2d du = o_.T * zz.segment<2>(2 * k) - Eigen::Vector2d(o_.ff[k].v, o_.ff[k].omega);
      const Eigen::Vector3d e = error(zz.segment<3>(2 * o_.N + 3 * k), k + 1);
      g.segment<2>(2 * k) = 2.0 * o_.T.transpose() * (o_.R * du);
      g.segment<3>(2 * o_.N + 3 * k) = 2.0 * error_jacobian(k + 1).transpose() * ((k == o_.N - 1 ? o_.Qf : o_.Q) * e);
    }
    return true;
  }
  // g = [X_{k+1} - F(X_k, T W_k) (3N); W_k - W_{k-1} (2N, W_{-1} = 0: w_prev is in the bounds)].
  bool eval_g(Index n, const Number* zv, bool, Index, Number* gv) override {
    const Eigen::Map<const Eigen::VectorXd> zz(zv, n);
    Eigen::Map<Eigen::VectorXd> g(gv, 5 * o_.N);
    for (int k = 0; k < o_.N; ++k) {
      const Eigen::Vector3d xk = k == 0 ? o_.x0 : Eigen::Vector3d(zz.segment<3>(2 * o_.N + 3 * (k - 1)));
      g.segment<3>(3 * k) =
          zz.segment<3>(2 * o_.N + 3 * k) - mpc::arc_step(xk, o_.T * zz.segment<2>(2 * k), o_.dt).next;
      g.segment<2>(3 * o_.N + 2 * k) =
          zz.segment<2>(2 * k) - (k == 0 ? Eigen::Vector2d::Zero() : Eigen::Vector2d(zz.segment<2>(2 * (k - 1))));
    }
    return true;
  }
  bool eval_jac_g(Index n, const Number* zv, bool, Index m, Index, Index* row, Index* col, Number* values) override {
    if (!values) {
      for (Index i = 0, k = 0; i < m; ++i)
        for (Index j = 0; j < n; ++j, ++k) {
          row[k] = i;
          col[k] = j;
        }
      return true;
    }
    const Eigen::Map<const Eigen::VectorXd> zz(zv, n);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, n);
    for (int k = 0; k < o_.N; ++k) {
      const Eigen::Vector3d xk = k == 0 ? o_.x0 : Eigen::Vector3d(zz.segment<3>(2 * o_.N + 3 * (k - 1)));
      const mpc::ArcStep st = mpc::arc_step(xk, o_.T * zz.segment<2>(2 * k), o_.dt);
      J.block<3, 3>(3 * k, 2 * o_.N + 3 * k) = Eigen::Matrix3d::Identity();
      if (k > 0) J.block<3, 3>(3 * k, 2 * o_.N + 3 * (k - 1)) = -st.A;
      J.block<3, 2>(3 * k, 2 * k) = -st.B * o_.T;
      J.block<2, 2>(3 * o_.N + 2 * k, 2 * k) = Eigen::Matrix2d::Identity();
      if (k > 0) J.block<2, 2>(3 * o_.N + 2 * k, 2 * (k - 1)) = -Eigen::Matrix2d::Identity();
    }
    // Row-major, as the structure above.
    for (Index i = 0, k = 0; i < m; ++i)
      for (Index j = 0; j < n; ++j, ++k) values[k] = J(i, j);
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* zv, const Number*, const Number*, Index,
                         const Number*, const Number*, Number value, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    z = Eigen::Map<const Eigen::VectorXd>(zv, n);
    f = value;
  }

 private:
  const Ocp& o_;
};

struct Case {
  Eigen::Vector3d error;
  WheelSpeeds measured;
  double w_max, a_max;
  int N;
};

TEST(NmpcIpopt, ConvergedSqpIsIpoptsOptimum) {
  FigureEightParams fe;
  fe.period_s = 20.0;
  const auto eight = make_figure_eight(fe);
  const double inf = std::numeric_limits<double>::infinity();
  const Case cases[] = {
      {{0.1, -0.15, 0.4}, {0.0, 0.0}, inf, inf, 10},
      {{0.1, -0.15, 0.4}, {0.0, 0.0}, 6.0, 50.0, 20},
      {{-0.3, 0.4, 1.0}, {-2.03, -1.07}, 6.0, 20.0, 10},
  };
  for (const Case& cs : cases) {
    const double dt = 0.02, t = 2.0;
    ControllerSetup setup;
    setup.period_s = dt;
    NmpcParams p;
    p.horizon = cs.N;
    p.limits.max_wheel_speed_radps = cs.w_max;
    p.limits.max_wheel_accel_radps2 = cs.a_max;
    NmpcController c(p, setup);
    const Observation obs =
        testing::observe(*eight, t, testing::pose_at_error(eight->sample(t).pose, cs.error), cs.measured, cs.N, dt);
    c.reset(obs);
    double step = inf;
    for (int it = 0; it < 100 && step > 1e-12; ++it) step = c.iterate(obs);
    ASSERT_LT(step, 1e-11);
    int active = 0;
    for (int i = 0; i < c.last_result().y.size(); ++i) active += c.last_result().y(i) != 0.0;
    for (int i = 0; i < c.last_result().z.size(); ++i) active += c.last_result().z(i) != 0.0;

    Ocp o;
    o.N = cs.N;
    o.dt = dt;
    o.x0 = Eigen::Vector3d(obs.pose.x, obs.pose.y, obs.pose.theta);
    o.refs = mpc::horizon_references(obs, cs.N, dt);
    o.ff = mpc::stage_feedforward(o.refs);
    o.Q = p.weights.q.asDiagonal();
    o.R = p.weights.r.asDiagonal();
    o.Qf = mpc::terminal_weight(p.weights, o.ff.back().v, o.ff.back().omega, dt);
    o.T = mpc::twist_from_wheels(setup.geometry);
    o.limits = p.limits;
    o.w_prev = mpc::clip_speed({cs.measured.left, cs.measured.right}, p.limits);

    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    app->Options()->SetNumericValue("tol", 1e-11);
    app->Options()->SetIntegerValue("print_level", 0);
    app->Options()->SetStringValue("sb", "yes");
    app->Options()->SetStringValue("hessian_approximation", "limited-memory");
    app->Options()->SetNumericValue("bound_relax_factor", 0.0);
    app->Options()->SetIntegerValue("max_iter", 5000);
    ASSERT_EQ(app->Initialize(), Ipopt::Solve_Succeeded);
    Ipopt::SmartPtr<OcpAsNlp> nlp = new OcpAsNlp(o);
    const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
    ASSERT_TRUE(st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level) << static_cast<int>(st);

    double dw = 0.0;
    for (int k = 0; k < cs.N; ++k)
      dw = std::max(dw, (c.plan_inputs()[k] - nlp->z.segment<2>(2 * k)).cwiseAbs().maxCoeff());
    const double J = c.cost(obs);
    std::printf("N %d, limits %g / %g: %d active; |W_sqp - W_ipopt| = %.2e rad/s, cost %.12f vs Ipopt %.12f\n",
                cs.N, cs.w_max, cs.a_max, active, dw, J, nlp->f);
    EXPECT_LT(dw, 1e-6);
    EXPECT_LT(std::abs(J - nlp->f), 1e-9 * std::max(1.0, std::abs(nlp->f)));
    if (std::isfinite(cs.w_max)) {
      EXPECT_GT(active, 0);
    }
  }
}

}  // namespace
}  // namespace trackbench
