// Random convex QPs with a known optimum, built through the KKT conditions (tests/solvers).
//
// Pick x*, H = M M' (+ a small identity when strictly convex), A, and for each row of A and each
// bound a role: equality, active at its lower or upper bound (with a dual of the right sign,
// sometimes zero: weakly active), inactive (one- or two-sided, or free). Set the bounds around
// A x* accordingly, then g = -(H x* + A'y* + z*): (x*, y*, z*) satisfies the KKT conditions of a
// convex problem, so x* is optimal and f(x*) is the optimum (unique x* when H is definite).
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <limits>
#include <random>

#include "solvers/dense_qp.h"

namespace trackbench::solvers::testing {

struct KnownQp {
  QpProblem problem;
  Eigen::VectorXd x_star, y_star, z_star;
  double f_star = 0;
  int n_equalities = 0;
  int n_active = 0;
};

struct RandomQpOptions {
  int n_min = 1, n_max = 40;
  int m_min = 0, m_max = 40;
  bool allow_semidefinite = true;  // some H of low rank (objective still unique)
};

// Deterministic from the generator's state (std::mt19937_64 is specified bit for bit).
inline KnownQp random_known_qp(std::mt19937_64& rng, const RandomQpOptions& o = {}) {
  const double inf = std::numeric_limits<double>::infinity();
  auto uniform = [&rng](double a, double b) { return a + (b - a) * (static_cast<double>(rng() >> 11) * 0x1.0p-53); };
  auto pick = [&rng](int a, int b) { return a + static_cast<int>(rng() % static_cast<std::uint64_t>(b - a + 1)); };
  KnownQp k;
  const int n = pick(o.n_min, o.n_max);
  const int m = pick(o.m_min, o.m_max);
  QpProblem& q = k.problem;
  // H: full rank, or rank r < n for a semi-definite one (one problem in five when allowed).
  const bool semidefinite = o.allow_semidefinite && n > 1 && pick(0, 4) == 0;
  const int rank = semidefinite ? pick(1, n - 1) : n;
  Eigen::MatrixXd M(n, rank);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < rank; ++j) M(i, j) = uniform(-1, 1);
  q.H = M * M.transpose();
  if (!semidefinite) q.H.diagonal().array() += uniform(0.01, 1.0);
  q.A.resize(m, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) q.A(i, j) = uniform(-1, 1);
  k.x_star.resize(n);
  for (int j = 0; j < n; ++j) k.x_star[j] = uniform(-2, 2);
  q.l.resize(m);
  q.u.resize(m);
  q.lb.resize(n);
  q.ub.resize(n);
  k.y_star = Eigen::VectorXd::Zero(m);
  k.z_star = Eigen::VectorXd::Zero(n);
  // At most n rows active in all (equalities included), so the active rows are (generically)
  // independent; semi-definite problems get enough active rows to pin the objective down too.
  int budget = n;
  auto role = [&](double v, double& lo, double& hi, double& dual) {
    const int r = pick(0, 9);
    const bool can_activate = budget > 0;
    if (r == 0 && can_activate) {  // equality
      lo = hi = v;
      dual = uniform(-2, 2);
      --budget;
      ++k.n_equalities;
      ++k.n_active;
    } else if (r <= 3 && can_activate) {  // active at one side, the other side finite or not
      const bool upper = pick(0, 1) == 1;
      const bool weak = pick(0, 19) == 0;
      const double mag = weak ? 0.0 : uniform(0.1, 2.0);
      const bool two_sided = pick(0, 1) == 1;
      if (upper) {
        hi = v;
        lo = two_sided ? v - uniform(0.5, 3) : -inf;
        dual = mag;
      } else {
        lo = v;
        hi = two_sided ? v + uniform(0.5, 3) : inf;
        dual = -mag;
      }
      --budget;
      ++k.n_active;
    } else {  // inactive: two-sided, one-sided either way, or free
      const int t = pick(0, 3);
      lo = (t == 0 || t == 1) ? v - uniform(0.1, 3) : -inf;
      hi = (t == 0 || t == 2) ? v + uniform(0.1, 3) : inf;
      if (t == 3 && pick(0, 1)) {  // a free row now and then, otherwise a one-sided row
        lo = v - uniform(0.1, 3);
      }
      dual = 0;
    }
  };
  const Eigen::VectorXd ax = q.A * k.x_star;
  for (int i = 0; i < m; ++i) role(ax[i], q.l[i], q.u[i], k.y_star[i]);
  for (int j = 0; j < n; ++j) role(k.x_star[j], q.lb[j], q.ub[j], k.z_star[j]);
  // Bounded even when H is only semi-definite: x* is a KKT point of a convex problem, hence a
  // global minimiser.
  q.g = -(q.H * k.x_star + q.A.transpose() * k.y_star + k.z_star);
  k.f_star = objective(q, k.x_star);
  return k;
}

}  // namespace trackbench::solvers::testing
