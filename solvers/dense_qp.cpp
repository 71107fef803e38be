// The dense QP solver: validation, the interior point, the active-set solve (docs/solver.md).
#include "solvers/dense_qp.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <vector>

namespace trackbench::solvers {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kInf = std::numeric_limits<double>::infinity();

double inf_norm(const VectorXd& v) { return v.size() == 0 ? 0.0 : v.lpNorm<Eigen::Infinity>(); }

// The Cholesky factor of M, or of M shifted by the smallest of 1e-14, 1e-12, ... 1e0 times its
// scale (1 + its largest diagonal entry) that is positive definite in floating point; M is given
// back as it was. False when no shift up to the scale itself gives a factor.
bool shifted_cholesky(MatrixXd& M, Eigen::LLT<MatrixXd>& llt) {
  const double scale = 1.0 + M.diagonal().cwiseAbs().maxCoeff();
  double delta = 1e-14 * scale;
  for (int attempt = 0; attempt < 8; ++attempt, delta *= 100) {
    M.diagonal().array() += delta;
    llt.compute(M);
    M.diagonal().array() -= delta;
    if (llt.info() == Eigen::Success) return true;
  }
  return false;
}

// The p = m + n rows of C = [A; I], each with its bounds and kind.
enum class RowKind : signed char { free_row, inequality, equality };

struct QpData {
  int n = 0;
  int m = 0;
  int p = 0;
  MatrixXd H;  // symmetrised
  VectorXd g;
  MatrixXd A;             // the rows of the problem's A, each divided by its largest entry
  VectorXd row_scale;     // m: A here = diag(row_scale) * A of the problem
  double cost_scale = 1;  // H, g here = those of the problem / cost_scale
  VectorXd lo;  // p, -inf where absent
  VectorXd hi;  // p, +inf where absent
  std::vector<RowKind> kind;
  std::vector<int> equalities;  // row indices

  bool has_lo(int i) const { return lo[i] > -kInf; }
  bool has_hi(int i) const { return hi[i] < kInf; }
  VectorXd times_c(const VectorXd& x) const {  // C x
    VectorXd out(p);
    if (m > 0) out.head(m).noalias() = A * x;
    out.tail(n) = x;
    return out;
  }
  VectorXd times_ct(const VectorXd& v) const {  // C' v
    VectorXd out = v.tail(n);
    if (m > 0) out.noalias() += A.transpose() * v.head(m);
    return out;
  }
  double c_row_dot(int i, const VectorXd& x) const { return i < m ? A.row(i).dot(x) : x[i - m]; }
};

bool finite_matrix(const MatrixXd& a) { return a.size() == 0 || a.allFinite(); }

// Validates and fills QpData; returns an empty string or the reason the input is refused.
std::string prepare(const QpProblem& q, const QpSettings& s, QpData& d) {
  const auto n = q.H.rows();
  if (n == 0) return "H is empty: no variables";
  if (q.H.cols() != n) return "H is " + std::to_string(q.H.rows()) + " x " + std::to_string(q.H.cols()) + ", not square";
  if (q.g.size() != n) return "g has " + std::to_string(q.g.size()) + " entries, H has " + std::to_string(n) + " rows";
  const auto m = q.A.rows();
  if (m > 0 && q.A.cols() != n)
    return "A has " + std::to_string(q.A.cols()) + " columns, expected " + std::to_string(n);
  if (q.l.size() != m || q.u.size() != m)
    return "l and u have " + std::to_string(q.l.size()) + " and " + std::to_string(q.u.size()) +
           " entries, A has " + std::to_string(m) + " rows";
  if (q.lb.size() != 0 && q.lb.size() != n) return "lb has " + std::to_string(q.lb.size()) + " entries, expected " + std::to_string(n) + " or 0";
  if (q.ub.size() != 0 && q.ub.size() != n) return "ub has " + std::to_string(q.ub.size()) + " entries, expected " + std::to_string(n) + " or 0";
  if (!finite_matrix(q.H)) return "H has a NaN or infinite entry";
  if (!finite_matrix(q.g)) return "g has a NaN or infinite entry";
  if (!finite_matrix(q.A)) return "A has a NaN or infinite entry";
  const double hmax = q.H.cwiseAbs().maxCoeff();
  double asym = 0;  // max |H - H'|, without a temporary
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = j + 1; i < n; ++i) asym = std::max(asym, std::abs(q.H(i, j) - q.H(j, i)));
  if (asym > s.symmetry_tolerance * (1.0 + hmax)) {
    std::ostringstream out;
    out << "H is not symmetric: max |H - H'| = " << asym;
    return out.str();
  }
  d.n = static_cast<int>(n);
  d.m = static_cast<int>(m);
  d.p = d.n + d.m;
  // Scaling: the objective by the size of its data, each row of A by its largest entry, so that
  // the interior point's start (slacks and duals of 1) is of the right size whatever the units.
  // The duals are scaled back: y = cost_scale * row_scale .* y_here, z = cost_scale * z_here.
  d.cost_scale = std::max(hmax, inf_norm(q.g));
  if (!(d.cost_scale > 0)) d.cost_scale = 1.0;
  d.H = (0.5 / d.cost_scale) * (q.H + q.H.transpose());
  d.g = q.g / d.cost_scale;
  d.A = q.A;
  d.row_scale = VectorXd::Ones(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const double rmax = q.A.row(i).cwiseAbs().maxCoeff();
    if (rmax > 0) d.row_scale[i] = 1.0 / rmax;
    d.A.row(i) *= d.row_scale[i];
  }
  d.lo.resize(d.p);
  d.hi.resize(d.p);
  for (int i = 0; i < d.p; ++i) {
    const bool bound = i >= d.m;
    const char* what = bound ? "lb/ub" : "l/u";
    const int k = bound ? i - d.m : i;
    double lo = bound ? (q.lb.size() ? q.lb[k] : -kInf) : q.l[k];
    double hi = bound ? (q.ub.size() ? q.ub[k] : kInf) : q.u[k];
    if (std::isnan(lo) || std::isnan(hi)) return std::string(what) + " row " + std::to_string(k) + " is NaN";
    if (lo >= s.infinity) return std::string(what) + " row " + std::to_string(k) + ": the lower bound is +inf";
    if (hi <= -s.infinity) return std::string(what) + " row " + std::to_string(k) + ": the upper bound is -inf";
    if (lo <= -s.infinity) lo = -kInf;
    if (hi >= s.infinity) hi = kInf;
    if (lo > hi) {
      std::ostringstream out;
      out << what << " row " << k << ": lower bound " << lo << " > upper bound " << hi;
      return out.str();
    }
    const double r = bound ? 1.0 : d.row_scale[k];
    d.lo[i] = lo * r;  // +-inf stays infinite
    d.hi[i] = hi * r;
  }
  d.kind.assign(d.p, RowKind::free_row);
  d.equalities.clear();
  for (int i = 0; i < d.p; ++i) {
    if (d.lo[i] == d.hi[i]) {
      d.kind[i] = RowKind::equality;
      d.equalities.push_back(i);
    } else if (d.has_lo(i) || d.has_hi(i)) {
      d.kind[i] = RowKind::inequality;
    }
  }
  return "";
}

// Convexity: a Cholesky factorisation of H; if it fails, of H + tolerance * max|H| I; if that fails
// too, the smallest eigenvalue decides (below -tolerance * max|H|: not convex). The check runs on
// the scaled H; the eigenvalue reported is the problem's. Returns an empty string, or why.
std::string check_convex(const QpData& d, const QpSettings& s) {
  const double scale = d.H.cwiseAbs().maxCoeff();
  if (Eigen::LLT<MatrixXd>(d.H).info() == Eigen::Success) return "";
  if (scale > 0 &&
      Eigen::LLT<MatrixXd>(d.H + (s.tolerance * scale) * MatrixXd::Identity(d.n, d.n)).info() == Eigen::Success)
    return "";
  const double lmin = Eigen::SelfAdjointEigenSolver<MatrixXd>(d.H, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
  if (lmin >= -s.tolerance * scale) return "";
  std::ostringstream out;
  out << "H is not positive semi-definite: smallest eigenvalue " << lmin * d.cost_scale;
  return out.str();
}

// Splits the stacked duals w (p) into y (m) and z (n).
void split_duals(const QpData& d, const VectorXd& w, VectorXd& y, VectorXd& z) {
  y = d.cost_scale * d.row_scale.cwiseProduct(w.head(d.m));
  z = d.cost_scale * w.tail(d.n);
}

// ---- the exact active-set solve -------------------------------------------------------------------
// state[i]: 0 inactive, -1 at its lower bound, +1 at its upper bound; equalities are always active.
// The equality-constrained QP on the active rows is solved exactly: active bounds fix their
// variables, the rest (free variables F, active rows a of A) solve
//     [H_FF  A_aF'] [x_F]   [-g_F - H_FB x_B]
//     [A_aF    0  ] [y_a] = [b_a - A_aB x_B ]
// by LU with a tiny regularisation and three steps of iterative refinement on the exact matrix.
// Then primal-dual active-set updates (drop rows whose dual has the wrong sign, add rows the point
// violates) until nothing changes or `max_iterations` solves were made.
struct ActiveSetOutcome {
  bool converged = false;
  int solves = 0;
};

// The KKT matrices of the active-set solve, kept by the solver between solves (DenseQpSolver's
// workspace) so that a warm-started MPC solve allocates no large matrix: the blocks used are the
// top-left corners.
struct KktBuffers {
  MatrixXd K;     // the exact matrix
  MatrixXd Kreg;  // regularised, factored in place
};

ActiveSetOutcome active_set_solve(const QpData& d, std::vector<signed char>& state, const QpSettings& s,
                                  int max_iterations, KktBuffers& buffers, VectorXd& x, VectorXd& w) {
  ActiveSetOutcome out;
  const int n = d.n;
  std::vector<int> free_vars;
  std::vector<int> rows;
  VectorXd x_fixed(n);
  for (;;) {
    if (out.solves >= max_iterations) return out;
    ++out.solves;
    free_vars.clear();
    rows.clear();
    x_fixed.setZero();
    std::vector<char> fixed(n, 0);
    for (int i = 0; i < d.p; ++i) {
      const bool active = d.kind[i] == RowKind::equality || state[i] != 0;
      if (!active) continue;
      const double b = d.kind[i] == RowKind::equality ? d.lo[i] : (state[i] < 0 ? d.lo[i] : d.hi[i]);
      if (i >= d.m) {
        fixed[i - d.m] = 1;
        x_fixed[i - d.m] = b;
      } else {
        rows.push_back(i);
      }
    }
    for (int j = 0; j < n; ++j)
      if (!fixed[j]) free_vars.push_back(j);
    const int nf = static_cast<int>(free_vars.size());
    const int na = static_cast<int>(rows.size());
    const int size = nf + na;
    VectorXd xs = x_fixed;
    VectorXd ya = VectorXd::Zero(na);
    if (size > 0) {
      if (buffers.K.rows() < size) {
        buffers.K.resize(size, size);
        buffers.Kreg.resize(size, size);
      }
      auto K = buffers.K.topLeftCorner(size, size);
      K.setZero();
      VectorXd rhs(size);
      const VectorXd hx_fixed = d.H * x_fixed;
      for (int a = 0; a < nf; ++a) {
        for (int b = 0; b < nf; ++b) K(a, b) = d.H(free_vars[a], free_vars[b]);
        rhs[a] = -d.g[free_vars[a]] - hx_fixed[free_vars[a]];
      }
      for (int r = 0; r < na; ++r) {
        const int i = rows[r];
        for (int a = 0; a < nf; ++a) {
          K(nf + r, a) = d.A(i, free_vars[a]);
          K(a, nf + r) = d.A(i, free_vars[a]);
        }
        const double b = d.kind[i] == RowKind::equality ? d.lo[i] : (state[i] < 0 ? d.lo[i] : d.hi[i]);
        rhs[nf + r] = b - d.A.row(i).dot(x_fixed);
      }
      const double scale = 1.0 + K.cwiseAbs().maxCoeff();
      const double delta = 1e-13 * scale;
      Eigen::Ref<MatrixXd> Kreg(buffers.Kreg.topLeftCorner(size, size));
      Kreg = K;
      Kreg.topLeftCorner(nf, nf).diagonal().array() += delta;
      Kreg.bottomRightCorner(na, na).diagonal().array() -= delta;
      Eigen::PartialPivLU<Eigen::Ref<MatrixXd>> lu(Kreg);  // in place
      VectorXd sol = lu.solve(rhs);
      for (int refine = 0; refine < 3; ++refine) sol += lu.solve(rhs - K * sol);
      if (!sol.allFinite()) return out;
      for (int a = 0; a < nf; ++a) xs[free_vars[a]] = sol[a];
      ya = sol.tail(na);
    }
    // Duals: y on the active rows of A, then z = -(H x + g + A' y) on the fixed variables.
    VectorXd wn = VectorXd::Zero(d.p);
    for (int r = 0; r < na; ++r) wn[rows[r]] = ya[r];
    VectorXd grad = d.H * xs + d.g;
    if (d.m > 0) grad.noalias() += d.A.transpose() * wn.head(d.m);
    for (int j = 0; j < n; ++j)
      if (fixed[j]) wn[d.m + j] = -grad[j];
    const VectorXd cx = d.times_c(xs);
    const double ptol = s.tolerance * (1.0 + inf_norm(cx));
    const double dtol = s.tolerance * (1.0 + inf_norm(wn));
    bool changed = false;
    for (int i = 0; i < d.p; ++i) {
      if (d.kind[i] != RowKind::inequality) continue;
      if (state[i] < 0 && wn[i] > dtol) {
        state[i] = 0;
        changed = true;
      } else if (state[i] > 0 && wn[i] < -dtol) {
        state[i] = 0;
        changed = true;
      } else if (state[i] == 0) {
        if (d.has_lo(i) && cx[i] < d.lo[i] - ptol) {
          state[i] = -1;
          changed = true;
        } else if (d.has_hi(i) && cx[i] > d.hi[i] + ptol) {
          state[i] = 1;
          changed = true;
        }
      }
    }
    x = xs;
    w = wn;
    if (!changed) {
      // Signs within the tolerance: a dual of the wrong sign by less than dtol is zero.
      for (int i = 0; i < d.p; ++i) {
        if (d.kind[i] != RowKind::inequality) continue;
        if ((state[i] < 0 && w[i] > 0) || (state[i] > 0 && w[i] < 0)) w[i] = 0;
      }
      out.converged = true;
      return out;
    }
  }
}

// ---- the interior point -----------------------------------------------------------------------------
// Slacks sl = C x - lo >= 0 and su = hi - C x >= 0 on the finite sides of the inequality rows, with
// duals zl, zu >= 0; equality rows keep a free dual ye and no slack. The stacked dual of the result
// is w = zu - zl (+ ye on the equalities): Lagrangian f + w'(C x), the documented convention.
class InteriorPoint {
 public:
  InteriorPoint(const QpData& d, const QpSettings& s, const VectorXd* x0) : d_(d), s_(s) {
    const int p = d.p;
    x_ = x0 ? *x0 : VectorXd::Zero(d.n);
    sl_ = VectorXd::Zero(p);
    su_ = VectorXd::Zero(p);
    zl_ = VectorXd::Zero(p);
    zu_ = VectorXd::Zero(p);
    ye_ = VectorXd::Zero(static_cast<Eigen::Index>(d.equalities.size()));
    const VectorXd cx = d.times_c(x_);
    pairs_ = 0;
    for (int i = 0; i < p; ++i) {
      if (d.kind[i] != RowKind::inequality) continue;
      if (d.has_lo(i)) {
        sl_[i] = std::max(cx[i] - d.lo[i], 1.0);
        zl_[i] = 1.0;
        ++pairs_;
      }
      if (d.has_hi(i)) {
        su_[i] = std::max(d.hi[i] - cx[i], 1.0);
        zu_[i] = 1.0;
        ++pairs_;
      }
    }
    const int me = static_cast<int>(d.equalities.size());
    Ae_.resize(me, d.n);
    be_.resize(me);
    for (int e = 0; e < me; ++e) {
      const int i = d.equalities[e];
      if (i < d.m) {
        Ae_.row(e) = d.A.row(i);
      } else {
        Ae_.row(e).setZero();
        Ae_(e, i - d.m) = 1.0;
      }
      be_[e] = d.lo[i];
    }
  }

  // Iterates until the scaled residuals are below `tol`, a certificate is found, or the
  // iteration budget is spent. Returns solved / infeasible / unbounded / iteration_limit.
  QpStatus run(double tol, int budget) {
    for (;;) {
      residuals();
      if (primal_ <= tol && dual_ <= tol && gap_ <= tol) return QpStatus::solved;
      if (infeasibility_certificate()) return QpStatus::infeasible;
      if (iterations_ >= budget) return QpStatus::iteration_limit;
      ++iterations_;
      if (!step()) return QpStatus::iteration_limit;
      if (unbounded_) return QpStatus::unbounded;
    }
  }

  int iterations() const { return iterations_; }
  const VectorXd& x() const { return x_; }
  const std::string& note() const { return note_; }
  VectorXd duals() const {
    VectorXd w = zu_ - zl_;
    for (size_t e = 0; e < d_.equalities.size(); ++e) w[d_.equalities[e]] = ye_[static_cast<Eigen::Index>(e)];
    return w;
  }
  // The active set the iterate points at: a row whose dual exceeds its slack.
  std::vector<signed char> active_set() const {
    std::vector<signed char> state(d_.p, 0);
    for (int i = 0; i < d_.p; ++i) {
      if (d_.kind[i] != RowKind::inequality) continue;
      if (d_.has_lo(i) && zl_[i] > sl_[i]) state[i] = -1;
      if (d_.has_hi(i) && zu_[i] > su_[i]) state[i] = 1;
    }
    return state;
  }

 private:
  void residuals() {
    cx_ = d_.times_c(x_);
    hx_ = d_.H * x_;
    w_ = duals();
    ctw_ = d_.times_ct(w_);
    rd_ = hx_ + d_.g + ctw_;
    rl_ = VectorXd::Zero(d_.p);
    ru_ = VectorXd::Zero(d_.p);
    double pmax = 0;
    double cmax = 0;
    for (int i = 0; i < d_.p; ++i) {
      if (d_.kind[i] != RowKind::inequality) continue;
      if (d_.has_lo(i)) {
        rl_[i] = cx_[i] - sl_[i] - d_.lo[i];
        pmax = std::max(pmax, std::abs(rl_[i]));
        cmax = std::max(cmax, sl_[i] * zl_[i]);
      }
      if (d_.has_hi(i)) {
        ru_[i] = cx_[i] + su_[i] - d_.hi[i];
        pmax = std::max(pmax, std::abs(ru_[i]));
        cmax = std::max(cmax, su_[i] * zu_[i]);
      }
    }
    re_ = Ae_ * x_ - be_;
    pmax = std::max(pmax, inf_norm(re_));
    mu_ = 0;
    for (int i = 0; i < d_.p; ++i) mu_ += sl_[i] * zl_[i] + su_[i] * zu_[i];
    if (pairs_ > 0) mu_ /= pairs_;
    const double cxn = inf_norm(cx_);
    primal_ = pmax / (1.0 + cxn);
    dual_ = inf_norm(rd_) / (1.0 + std::max({inf_norm(hx_), inf_norm(d_.g), inf_norm(ctw_), inf_norm(w_)}));
    gap_ = cmax / (1.0 + inf_norm(w_) * cxn);
  }

  // Farkas: a dual w with C'w ~ 0 and support(w) = sum hi_i w_i+ + lo_i w_i- < 0 proves
  // l <= C x <= u empty, since for any feasible x support(w) >= w'C x = x'C'w ~ 0.
  bool infeasibility_certificate() const {
    const double nu = inf_norm(w_);
    if (!(nu > 1.0)) return false;
    const VectorXd wn = w_ / nu;
    const VectorXd ctw = d_.times_ct(wn);
    double support = 0;
    for (int i = 0; i < d_.p; ++i) {
      if (wn[i] > 0) support += d_.hi[i] * wn[i];
      if (wn[i] < 0) support += d_.lo[i] * wn[i];
    }
    if (!std::isfinite(support)) return false;
    const double scale = 1.0 + (d_.m > 0 ? d_.A.cwiseAbs().maxCoeff() : 0.0);
    // The support of a true certificate is of the size of the contradiction (w is normalised):
    // sqrt(tolerance) keeps a degenerate feasible problem, whose duals may grow too, from passing.
    // And the support must be well below what a point the size of the iterate could explain
    // (support >= -|x|_1 |C'w| for a feasible x of that size).
    const double explained = x_.lpNorm<1>() * inf_norm(ctw);
    return inf_norm(ctw) <= s_.infeasibility_tolerance * scale && support < -std::sqrt(s_.infeasibility_tolerance) &&
           support < -10.0 * explained;
  }

  bool factor() {
    D_ = VectorXd::Zero(d_.p);
    for (int i = 0; i < d_.p; ++i) {
      if (d_.kind[i] != RowKind::inequality) continue;
      if (d_.has_lo(i)) D_[i] += zl_[i] / sl_[i];
      if (d_.has_hi(i)) D_[i] += zu_[i] / su_[i];
    }
    // M = H + A' D A + D_bounds, only its lower triangle (all the Cholesky reads): a rank-m update
    // by sqrt(D) A, half the work of the full product.
    M_ = d_.H;
    if (d_.m > 0) {
      const MatrixXd root_da = D_.head(d_.m).cwiseSqrt().asDiagonal() * d_.A;
      M_.selfadjointView<Eigen::Lower>().rankUpdate(root_da.transpose());
    }
    M_.diagonal() += D_.tail(d_.n);
    if (!shifted_cholesky(M_, llt_)) return false;
    if (Ae_.rows() > 0) {
      MiAe_ = llt_.solve(Ae_.transpose());
      MatrixXd S = Ae_ * MiAe_;
      if (!shifted_cholesky(S, llt_s_)) return false;
    }
    return true;
  }

  // One Newton solve for complementarity targets rcl, rcu (s zl + ... = rc).
  void newton(const VectorXd& rcl, const VectorXd& rcu, VectorXd& dx, VectorXd& dye, VectorXd& dsl,
              VectorXd& dsu, VectorXd& dzl, VectorXd& dzu) const {
    VectorXd q = VectorXd::Zero(d_.p);
    for (int i = 0; i < d_.p; ++i) {
      if (d_.kind[i] != RowKind::inequality) continue;
      if (d_.has_hi(i)) q[i] += (rcu[i] + zu_[i] * ru_[i]) / su_[i];
      if (d_.has_lo(i)) q[i] -= (rcl[i] - zl_[i] * rl_[i]) / sl_[i];
    }
    const VectorXd rhs = -rd_ - d_.times_ct(q);
    const VectorXd v = llt_.solve(rhs);
    if (Ae_.rows() > 0) {
      dye = llt_s_.solve(Ae_ * v + re_);
      dx = v - MiAe_ * dye;
    } else {
      dye.resize(0);
      dx = v;
    }
    const VectorXd cdx = d_.times_c(dx);
    dsl = VectorXd::Zero(d_.p);
    dsu = VectorXd::Zero(d_.p);
    dzl = VectorXd::Zero(d_.p);
    dzu = VectorXd::Zero(d_.p);
    for (int i = 0; i < d_.p; ++i) {
      if (d_.kind[i] != RowKind::inequality) continue;
      if (d_.has_lo(i)) {
        dsl[i] = cdx[i] + rl_[i];
        dzl[i] = (rcl[i] - zl_[i] * dsl[i]) / sl_[i];
      }
      if (d_.has_hi(i)) {
        dsu[i] = -ru_[i] - cdx[i];
        dzu[i] = (rcu[i] - zu_[i] * dsu[i]) / su_[i];
      }
    }
  }

  double max_step(const VectorXd& dsl, const VectorXd& dsu, const VectorXd& dzl, const VectorXd& dzu) const {
    double alpha = 1.0;
    for (int i = 0; i < d_.p; ++i) {
      if (d_.kind[i] != RowKind::inequality) continue;
      if (d_.has_lo(i)) {
        if (dsl[i] < 0) alpha = std::min(alpha, -sl_[i] / dsl[i]);
        if (dzl[i] < 0) alpha = std::min(alpha, -zl_[i] / dzl[i]);
      }
      if (d_.has_hi(i)) {
        if (dsu[i] < 0) alpha = std::min(alpha, -su_[i] / dsu[i]);
        if (dzu[i] < 0) alpha = std::min(alpha, -zu_[i] / dzu[i]);
      }
    }
    return alpha;
  }

  // A ray d (the step direction, normalised) with H d ~ 0, g'd < 0 and C d in the recession cone
  // of the constraints proves the objective unbounded below.
  bool unbounded_ray(const VectorXd& dx) const {
    const double nd = inf_norm(dx);
    if (!(nd > 0)) return false;
    const VectorXd dn = dx / nd;
    const double eps = s_.infeasibility_tolerance;
    const double hscale = 1.0 + d_.H.cwiseAbs().maxCoeff();
    if (inf_norm(d_.H * dn) > eps * hscale) return false;
    if (!(d_.g.dot(dn) < -eps * (1.0 + inf_norm(d_.g)))) return false;
    const VectorXd cd = d_.times_c(dn);
    const double cscale = eps * (1.0 + (d_.m > 0 ? d_.A.cwiseAbs().maxCoeff() : 0.0));
    for (int i = 0; i < d_.p; ++i) {
      if (d_.has_lo(i) && cd[i] < -cscale) return false;
      if (d_.has_hi(i) && cd[i] > cscale) return false;
    }
    return true;
  }

  // Mehrotra's predictor-corrector step. False when the normal equations cannot be factored.
  bool step() {
    if (!factor()) {
      note_ = "the Newton system could not be factored";
      return false;
    }
    VectorXd dx, dye, dsl, dsu, dzl, dzu;
    const VectorXd rcl_aff = -(sl_.cwiseProduct(zl_));
    const VectorXd rcu_aff = -(su_.cwiseProduct(zu_));
    newton(rcl_aff, rcu_aff, dx, dye, dsl, dsu, dzl, dzu);
    if (pairs_ == 0) {  // equality-constrained: one Newton step is the solution
      if (unbounded_ray(dx)) {
        unbounded_ = true;
        return true;
      }
      apply(1.0, dx, dye, dsl, dsu, dzl, dzu);
      return true;
    }
    const double a_aff = max_step(dsl, dsu, dzl, dzu);
    double mu_aff = 0;
    for (int i = 0; i < d_.p; ++i)
      mu_aff += (sl_[i] + a_aff * dsl[i]) * (zl_[i] + a_aff * dzl[i]) + (su_[i] + a_aff * dsu[i]) * (zu_[i] + a_aff * dzu[i]);
    mu_aff /= pairs_;
    const double sigma = std::pow(std::clamp(mu_aff / mu_, 0.0, 1.0), 3);
    VectorXd rcl(d_.p), rcu(d_.p);
    for (int i = 0; i < d_.p; ++i) {
      rcl[i] = sigma * mu_ - sl_[i] * zl_[i] - dsl[i] * dzl[i];
      rcu[i] = sigma * mu_ - su_[i] * zu_[i] - dsu[i] * dzu[i];
    }
    newton(rcl, rcu, dx, dye, dsl, dsu, dzl, dzu);
    if (!dx.allFinite()) {
      note_ = "the Newton step is not finite";
      return false;
    }
    if (unbounded_ray(dx)) {
      unbounded_ = true;
      return true;
    }
    const double alpha = std::min(1.0, 0.995 * max_step(dsl, dsu, dzl, dzu));
    apply(alpha, dx, dye, dsl, dsu, dzl, dzu);
    return true;
  }

  void apply(double alpha, const VectorXd& dx, const VectorXd& dye, const VectorXd& dsl, const VectorXd& dsu,
             const VectorXd& dzl, const VectorXd& dzu) {
    x_ += alpha * dx;
    if (dye.size() > 0) ye_ += alpha * dye;
    for (int i = 0; i < d_.p; ++i) {
      if (d_.kind[i] != RowKind::inequality) continue;
      if (d_.has_lo(i)) {
        sl_[i] += alpha * dsl[i];
        zl_[i] += alpha * dzl[i];
      }
      if (d_.has_hi(i)) {
        su_[i] += alpha * dsu[i];
        zu_[i] += alpha * dzu[i];
      }
    }
  }

  const QpData& d_;
  const QpSettings& s_;
  VectorXd x_, sl_, su_, zl_, zu_, ye_;
  MatrixXd Ae_;
  VectorXd be_;
  int pairs_ = 0;
  int iterations_ = 0;
  bool unbounded_ = false;
  std::string note_;
  // per-iteration
  VectorXd cx_, hx_, w_, ctw_, rd_, rl_, ru_, re_, D_;
  double mu_ = 0, primal_ = 0, dual_ = 0, gap_ = 0;
  MatrixXd M_, MiAe_;
  Eigen::LLT<MatrixXd> llt_, llt_s_;
};

QpResult finish(const QpProblem& q, const QpData& d, QpResult r, const VectorXd& x, const VectorXd& w) {
  r.x = x;
  split_duals(d, w, r.y, r.z);
  r.objective = objective(q, r.x);
  r.residuals = kkt_residuals(q, r.x, r.y, r.z);
  r.iterations = r.ipm_iterations + r.active_set_iterations;
  return r;
}

QpResult refused(QpStatus status, std::string message, const QpProblem& q) {
  QpResult r;
  r.status = status;
  r.message = std::move(message);
  const auto n = std::max<Eigen::Index>(q.H.rows(), 0);
  r.x = VectorXd::Zero(n);
  r.y = VectorXd::Zero(q.A.rows());
  r.z = VectorXd::Zero(n);
  r.objective = std::numeric_limits<double>::quiet_NaN();
  r.residuals.primal = r.residuals.dual = r.residuals.complementarity = kInf;
  r.residuals.primal_scaled = r.residuals.dual_scaled = r.residuals.complementarity_scaled = kInf;
  return r;
}

// The active set a warm start names: by the duals' signs if given, else by x on a bound.
std::vector<signed char> warm_active_set(const QpData& d, const QpWarmStart& warm, const QpSettings& s) {
  std::vector<signed char> state(d.p, 0);
  const bool duals = warm.y.size() == d.m && warm.z.size() == d.n && (d.m > 0 || warm.z.size() > 0);
  if (duals) {
    for (int i = 0; i < d.p; ++i) {
      if (d.kind[i] != RowKind::inequality) continue;
      const double wi = i < d.m ? warm.y[i] : warm.z[i - d.m];
      if (wi > 0 && d.has_hi(i)) state[i] = 1;
      if (wi < 0 && d.has_lo(i)) state[i] = -1;
    }
    return state;
  }
  const VectorXd cx = d.times_c(warm.x);
  const double tol = std::sqrt(s.tolerance) * (1.0 + inf_norm(cx));
  for (int i = 0; i < d.p; ++i) {
    if (d.kind[i] != RowKind::inequality) continue;
    if (d.has_lo(i) && cx[i] <= d.lo[i] + tol) state[i] = -1;
    if (d.has_hi(i) && cx[i] >= d.hi[i] - tol) state[i] = 1;
  }
  return state;
}

QpResult solve_impl(const QpProblem& q, const QpSettings& s, const QpWarmStart* warm, KktBuffers& buffers) {
  QpData d;
  std::string why;
  try {
    why = prepare(q, s, d);
  } catch (const std::exception& e) {
    return refused(QpStatus::bad_input, std::string("cannot read the problem: ") + e.what(), q);
  }
  if (!why.empty()) return refused(QpStatus::bad_input, why, q);
  if (!(s.tolerance > 0) || !(s.infeasibility_tolerance > 0) || s.max_iterations < 0 || s.max_active_set_iterations < 0)
    return refused(QpStatus::bad_input, "settings: tolerances must be > 0 and iteration limits >= 0", q);
  try {
    why = check_convex(d, s);
    if (!why.empty()) return refused(QpStatus::non_convex, why, q);

    QpResult r;
    const bool warm_ok = warm && warm->x.size() == d.n && warm->x.allFinite() && (warm->y.size() == 0 || warm->y.allFinite()) &&
                         (warm->z.size() == 0 || warm->z.allFinite());
    VectorXd x, w;
    // The active set `state` solved exactly and corrected by at most `cap` active-set steps: the
    // result when it satisfies the KKT conditions to the tolerance, else nothing.
    const auto solved_on = [&](std::vector<signed char> state, int cap, const char* message) -> std::optional<QpResult> {
      const ActiveSetOutcome as = active_set_solve(d, state, s, cap, buffers, x, w);
      r.active_set_iterations += as.solves;
      if (!as.converged) return std::nullopt;
      QpResult candidate = finish(q, d, r, x, w);
      if (candidate.residuals.max_scaled() > s.tolerance) return std::nullopt;
      candidate.status = QpStatus::solved;
      candidate.polished = true;
      candidate.message = message;
      return candidate;
    };
    // 1. Warm start: the previous active set solved exactly, corrected by active-set steps.
    if (warm_ok && s.max_active_set_iterations > 0)
      if (auto done = solved_on(warm_active_set(d, *warm, s), s.max_active_set_iterations,
                                "solved by the warm start's active set"))
        return *done;
    // 2. The interior point, polished once near the solution (1e-6) and once at the tolerance; if
    // neither polish holds, up to ten more iterations towards tolerance / 100 (the objective of an
    // unpolished point is off by its duality gap), falling back on the point at the tolerance.
    InteriorPoint ipm(d, s, warm_ok ? &warm->x : nullptr);
    const double loose = std::max(s.tolerance, 1e-6);
    QpStatus st = QpStatus::iteration_limit;
    QpResult at_tolerance;
    bool have_at_tolerance = false;
    for (int pass = 0; pass < 3; ++pass) {
      if (pass == 0 && !(s.polish && loose > s.tolerance)) continue;
      if (pass == 2 && !s.polish) break;
      const double target = pass == 0 ? loose : (pass == 1 ? s.tolerance : 1e-2 * s.tolerance);
      const int budget = pass == 2 ? std::min(s.max_iterations, ipm.iterations() + 10) : s.max_iterations;
      st = ipm.run(target, budget);
      r.ipm_iterations = ipm.iterations();
      if (st != QpStatus::solved) {
        if (have_at_tolerance) {
          at_tolerance.ipm_iterations = r.ipm_iterations;
          at_tolerance.active_set_iterations = r.active_set_iterations;
          at_tolerance.iterations = r.ipm_iterations + r.active_set_iterations;
          return at_tolerance;
        }
        break;
      }
      if (pass == 2) break;
      if (s.polish) {
        const int cap = pass == 0 ? std::min(3, s.max_active_set_iterations) : std::min(10, s.max_active_set_iterations);
        if (auto done = solved_on(ipm.active_set(), cap, "solved (interior point, polished)")) return *done;
      }
      if (pass == 1) {
        at_tolerance = finish(q, d, r, ipm.x(), ipm.duals());
        at_tolerance.status = QpStatus::solved;
        at_tolerance.message = "solved (interior point)";
        have_at_tolerance = true;
      }
    }
    QpResult out = finish(q, d, r, ipm.x(), ipm.duals());
    out.status = st;
    switch (st) {
      case QpStatus::solved:
        out.message = "solved (interior point)";
        if (out.residuals.max_scaled() > 10 * s.tolerance) {
          std::ostringstream m;
          m << "solved by the interior point's measure, but the KKT residual is " << out.residuals.max_scaled();
          out.message = m.str();
        }
        break;
      case QpStatus::infeasible:
        out.message = "primal infeasible: a Farkas certificate A'y + z ~ 0 with negative support was found";
        break;
      case QpStatus::unbounded:
        out.message = "unbounded below: a ray d with H d ~ 0, g'd < 0 that keeps every constraint was found";
        break;
      default: {
        std::ostringstream m;
        m << "iteration limit (" << s.max_iterations << " interior point iterations)";
        if (!ipm.note().empty()) m << ": " << ipm.note();
        out.message = m.str();
      }
    }
    return out;
  } catch (const std::exception& e) {
    return refused(QpStatus::bad_input, std::string("solver failure: ") + e.what(), q);
  }
}

}  // namespace

const char* to_string(QpStatus status) {
  switch (status) {
    case QpStatus::solved: return "solved";
    case QpStatus::infeasible: return "infeasible";
    case QpStatus::unbounded: return "unbounded";
    case QpStatus::non_convex: return "non_convex";
    case QpStatus::iteration_limit: return "iteration_limit";
    case QpStatus::bad_input: return "bad_input";
  }
  return "unknown";
}

double KktResiduals::max_scaled() const { return std::max({primal_scaled, dual_scaled, complementarity_scaled}); }

double objective(const QpProblem& problem, const Eigen::VectorXd& x) {
  return 0.5 * x.dot(problem.H * x) + problem.g.dot(x);
}

KktResiduals kkt_residuals(const QpProblem& q, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                           const Eigen::VectorXd& z) {
  KktResiduals r;
  const auto n = x.size();
  const auto m = q.A.rows();
  const VectorXd ax = m > 0 ? VectorXd(q.A * x) : VectorXd();
  const VectorXd hx = q.H * x;
  VectorXd grad = hx + q.g;
  VectorXd aty = VectorXd::Zero(n);
  if (m > 0 && y.size() == m) aty = q.A.transpose() * y;
  grad += aty;
  if (z.size() == n) grad += z;
  r.dual = inf_norm(grad);
  // One row: value v in [lo, hi] with dual w (positive: upper active).
  auto row = [&r](double v, double lo, double hi, double w) {
    r.primal = std::max(r.primal, std::max(lo - v, v - hi));
    if (w > 0) r.complementarity = std::max(r.complementarity, std::isfinite(hi) ? w * std::abs(hi - v) : kInf);
    if (w < 0) r.complementarity = std::max(r.complementarity, std::isfinite(lo) ? -w * std::abs(v - lo) : kInf);
  };
  for (Eigen::Index i = 0; i < m; ++i) row(ax[i], q.l[i], q.u[i], y.size() == m ? y[i] : 0.0);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double lo = q.lb.size() == n ? q.lb[j] : -kInf;
    const double hi = q.ub.size() == n ? q.ub[j] : kInf;
    row(x[j], lo, hi, z.size() == n ? z[j] : 0.0);
  }
  const double cx = std::max(inf_norm(ax), inf_norm(x));
  const double wn = std::max(y.size() == m ? inf_norm(y) : 0.0, z.size() == n ? inf_norm(z) : 0.0);
  r.primal_scaled = r.primal / (1.0 + cx);
  r.dual_scaled = r.dual / (1.0 + std::max({inf_norm(hx), inf_norm(q.g), inf_norm(aty), z.size() == n ? inf_norm(z) : 0.0}));
  r.complementarity_scaled = r.complementarity / (1.0 + wn * cx);
  return r;
}

struct DenseQpSolver::Workspace {
  KktBuffers kkt;
};

DenseQpSolver::DenseQpSolver(QpSettings settings) : settings_(settings), workspace_(std::make_unique<Workspace>()) {}
DenseQpSolver::~DenseQpSolver() = default;
DenseQpSolver::DenseQpSolver(DenseQpSolver&&) noexcept = default;
DenseQpSolver& DenseQpSolver::operator=(DenseQpSolver&&) noexcept = default;

QpResult DenseQpSolver::solve(const QpProblem& problem) {
  if (!workspace_) workspace_ = std::make_unique<Workspace>();  // after a move
  return solve_impl(problem, settings_, nullptr, workspace_->kkt);
}

QpResult DenseQpSolver::solve(const QpProblem& problem, const QpWarmStart& warm) {
  if (!workspace_) workspace_ = std::make_unique<Workspace>();
  return solve_impl(problem, settings_, &warm, workspace_->kkt);
}

QpResult solve_qp(const QpProblem& problem, const QpSettings& settings) {
  KktBuffers buffers;
  return solve_impl(problem, settings, nullptr, buffers);
}

}  // namespace trackbench::solvers
