#include "identification/identify.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

namespace trackbench::ident {

namespace {

constexpr int kMaxAutoDelay = 5;
constexpr std::size_t kSamplesPerParameter = 20;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

double value_at(const std::vector<double>& v, std::ptrdiff_t k) { return k < 0 ? 0.0 : v[static_cast<size_t>(k)]; }

TransferModel from_theta(const Eigen::VectorXd& theta, int n, int d) {
  TransferModel m;
  m.order = n;
  m.delay = d;
  for (int i = 0; i < n; ++i) m.a.push_back(theta(i));
  for (int i = 0; i < n; ++i) m.b.push_back(theta(n + i));
  return m;
}

Eigen::VectorXd theta_of(const TransferModel& m) {
  Eigen::VectorXd t(2 * m.order);
  for (int i = 0; i < m.order; ++i) {
    t(i) = m.a[static_cast<size_t>(i)];
    t(m.order + i) = m.b[static_cast<size_t>(i)];
  }
  return t;
}

// Least squares on the equation error over the estimation part of every channel.
struct ArxSolution {
  TransferModel model;
  double residual = 0.0;  // mean squared equation error
  Eigen::Index rank = 0;
};
ArxSolution arx(const std::vector<Channel>& chans, const std::vector<std::size_t>& n_est, int n, int d) {
  std::size_t rows = 0;
  for (size_t c = 0; c < chans.size(); ++c) rows += n_est[c];
  Eigen::MatrixXd Phi(static_cast<Eigen::Index>(rows), 2 * n);
  Eigen::VectorXd Y(static_cast<Eigen::Index>(rows));
  Eigen::Index r = 0;
  for (size_t c = 0; c < chans.size(); ++c) {
    const auto& u = chans[c].u;
    const auto& y = chans[c].y;
    for (std::size_t k = 0; k < n_est[c]; ++k, ++r) {
      const auto kk = static_cast<std::ptrdiff_t>(k);
      for (int i = 1; i <= n; ++i) {
        Phi(r, i - 1) = -value_at(y, kk - i);
        Phi(r, n + i - 1) = value_at(u, kk - i - d);
      }
      Y(r) = y[k];
    }
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Phi);
  ArxSolution s;
  s.rank = qr.rank();
  const Eigen::VectorXd theta = qr.solve(Y);
  s.model = from_theta(theta, n, d);
  s.residual = (Y - Phi * theta).squaredNorm() / static_cast<double>(rows);
  return s;
}

// Simulated output and its sensitivities to theta = [a; b], from rest.
//
// This is most of `identify`'s time (and under the sanitizers most of its tests'), so the loops
// read the samples through pointers, and only the first n + d ticks, which reach back before the
// record, test each index (`value_at`).
void simulate_with_gradient(const TransferModel& m, const std::vector<double>& u, std::size_t samples,
                            std::vector<double>& yhat, Eigen::MatrixXd* psi) {
  const std::ptrdiff_t n = m.order;
  const std::ptrdiff_t d = m.delay;
  const auto count = static_cast<std::ptrdiff_t>(samples);
  const double* a = m.a.data();
  const double* b = m.b.data();
  const double* in = u.data();
  yhat.assign(samples, 0.0);
  double* out = yhat.data();
  if (psi) psi->resize(count, 2 * n);  // every element is written below
  double* sens = psi ? psi->data() : nullptr;  // column-major: sens[p * count + k] = psi(k, p)
  for (std::ptrdiff_t k = 0; k < count; ++k) {
    double y = 0.0;
    if (k >= n + d) {
      for (std::ptrdiff_t i = 1; i <= n; ++i) y += -a[i - 1] * out[k - i] + b[i - 1] * in[k - i - d];
    } else {
      for (std::ptrdiff_t i = 1; i <= n; ++i)
        y += -a[i - 1] * value_at(yhat, k - i) + b[i - 1] * value_at(u, k - i - d);
    }
    out[k] = y;
    if (!sens) continue;
    // A(q) psi = the regressor of the parameter: -yhat(k-i) for a_i, u(k-i-d) for b_i.
    const std::ptrdiff_t back = std::min(n, k);  // psi(k - j) exists for j <= k
    for (std::ptrdiff_t p = 0; p < 2 * n; ++p) {
      double v = p < n ? -value_at(yhat, k - (p + 1)) : value_at(u, k - (p - n + 1) - d);
      double* column = sens + p * count;
      for (std::ptrdiff_t j = 1; j <= back; ++j) v -= a[j - 1] * column[k - j];
      column[k] = v;
    }
  }
}

double oe_cost(const TransferModel& m, const std::vector<Channel>& chans, const std::vector<std::size_t>& n_est) {
  double cost = 0.0;
  std::vector<double> yhat;
  for (size_t c = 0; c < chans.size(); ++c) {
    simulate_with_gradient(m, chans[c].u, n_est[c], yhat, nullptr);
    for (std::size_t k = 0; k < n_est[c]; ++k) cost += (chans[c].y[k] - yhat[k]) * (chans[c].y[k] - yhat[k]);
  }
  return std::isfinite(cost) ? cost : std::numeric_limits<double>::infinity();
}

bool stable(const TransferModel& m) {
  // Companion matrix of A(z) = z^n + a1 z^(n-1) + ... + an.
  const int n = m.order;
  Eigen::MatrixXd comp = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) comp(0, i) = -m.a[static_cast<size_t>(i)];
  for (int i = 1; i < n; ++i) comp(i, i - 1) = 1.0;
  return comp.eigenvalues().cwiseAbs().maxCoeff() < 1.0;
}

// The output of a state-space model driven by u delayed d ticks, from rest.
std::vector<double> simulate_state_space(const MotorModelParams& m, const std::vector<double>& u, int delay,
                                         std::size_t samples) {
  MotorModel motor(m);
  std::vector<double> y(samples);
  for (std::size_t k = 0; k < samples; ++k) {
    y[k] = motor.state_output();
    motor.advance(value_at(u, static_cast<std::ptrdiff_t>(k) - delay));
  }
  return y;
}

MotorModelParams held_second_order(const Eigen::Vector3d& p, double Ts) {
  return discretise_zoh(continuous_model(SecondOrderMotor{p(0), p(1), p(2)}), Ts);
}

double second_order_cost(const Eigen::Vector3d& p, const std::vector<Channel>& chans,
                         const std::vector<std::size_t>& n_est, int delay, double Ts) {
  if (!(p(0) > 0.0) || !(p(1) >= 0.0) || !(p(0) * Ts < 3.0)) return std::numeric_limits<double>::infinity();
  const MotorModelParams m = held_second_order(p, Ts);
  double cost = 0.0;
  for (size_t c = 0; c < chans.size(); ++c) {
    const std::vector<double> y = simulate_state_space(m, chans[c].u, delay, n_est[c]);
    for (std::size_t k = 0; k < n_est[c]; ++k) cost += (chans[c].y[k] - y[k]) * (chans[c].y[k] - y[k]);
  }
  return std::isfinite(cost) ? cost : std::numeric_limits<double>::infinity();
}

// The output sensitivities to (wn, zeta, dc_gain) by central differences, stacked over the
// estimation part of every channel, and the output errors.
void second_order_jacobian(const Eigen::Vector3d& p, const std::vector<Channel>& chans,
                           const std::vector<std::size_t>& n_est, int delay, double Ts, Eigen::MatrixXd& J,
                           Eigen::VectorXd& e) {
  std::size_t rows = 0;
  for (auto n : n_est) rows += n;
  J.resize(static_cast<Eigen::Index>(rows), 3);
  e.resize(static_cast<Eigen::Index>(rows));
  const auto outputs = [&](const Eigen::Vector3d& q) {
    const MotorModelParams m = held_second_order(q, Ts);
    std::vector<double> all;
    for (size_t c = 0; c < chans.size(); ++c) {
      const std::vector<double> y = simulate_state_space(m, chans[c].u, delay, n_est[c]);
      all.insert(all.end(), y.begin(), y.end());
    }
    return all;
  };
  const std::vector<double> y0 = outputs(p);
  Eigen::Index r = 0;
  for (size_t c = 0; c < chans.size(); ++c)
    for (std::size_t k = 0; k < n_est[c]; ++k, ++r) e(r) = chans[c].y[k] - y0[static_cast<size_t>(r)];
  for (int j = 0; j < 3; ++j) {
    const double h = 1e-6 * std::max(std::abs(p(j)), 1e-3);
    Eigen::Vector3d up = p, down = p;
    up(j) += h;
    down(j) -= h;
    const std::vector<double> yu = outputs(up), yd = outputs(down);
    for (Eigen::Index i = 0; i < J.rows(); ++i)
      J(i, j) = (yu[static_cast<size_t>(i)] - yd[static_cast<size_t>(i)]) / (2.0 * h);
  }
}

// Levenberg-Marquardt on (wn, zeta, dc_gain) with central-difference sensitivities; `jtj` is J'J
// at the returned optimum (for the parameters' covariance).
Eigen::Vector3d fit_second_order(Eigen::Vector3d p, const std::vector<Channel>& chans,
                                 const std::vector<std::size_t>& n_est, int delay, double Ts, int max_iterations,
                                 int& iterations, double& cost, Eigen::Matrix3d& jtj) {
  cost = second_order_cost(p, chans, n_est, delay, Ts);
  double lambda = 1e-3;
  Eigen::MatrixXd J;
  Eigen::VectorXd e;
  for (iterations = 0; iterations < max_iterations; ++iterations) {
    second_order_jacobian(p, chans, n_est, delay, Ts, J, e);
    const Eigen::Matrix3d JtJ = J.transpose() * J;
    const Eigen::Vector3d Jte = J.transpose() * e;
    bool improved = false, done = false;
    for (int attempt = 0; attempt < 30 && !improved; ++attempt) {
      Eigen::Matrix3d Aug = JtJ;
      Aug.diagonal() += lambda * JtJ.diagonal().cwiseMax(1e-12);
      const Eigen::Vector3d step = Aug.ldlt().solve(Jte);
      const Eigen::Vector3d trial = p + step;
      const double trial_cost = second_order_cost(trial, chans, n_est, delay, Ts);
      if (trial_cost < cost) {
        done = (cost - trial_cost) / std::max(cost, 1e-300) < 1e-12 || step.norm() <= 1e-12 * p.norm();
        p = trial;
        cost = trial_cost;
        lambda = std::max(lambda / 10.0, 1e-12);
        improved = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved || done) break;
  }
  second_order_jacobian(p, chans, n_est, delay, Ts, J, e);
  jtj = J.transpose() * J;
  return p;
}

// Stages 1 and 2 for one (order, delay): the least-squares start, then the output-error fit.
struct FreeFit {
  TransferModel arx, oe;
  double cost_arx = 0.0, cost_oe = 0.0;
  int iterations = 0;
  bool converged = false;
  Eigen::MatrixXd jtj;  // J'J of the output error at the optimum
};
FreeFit fit_free(const ArxSolution& start, const std::vector<Channel>& chans, const std::vector<std::size_t>& n_est,
                 int max_iterations) {
  FreeFit f;
  const int n = start.model.order;
  f.arx = start.model;
  f.cost_arx = oe_cost(f.arx, chans, n_est);
  // Levenberg-Marquardt on the output error (Marquardt's scaling by diag(J'J)).
  TransferModel m = f.arx;
  double cost = f.cost_arx;
  if (!stable(m)) {
    // An unstable least-squares start cannot be simulated; shrink its poles into the unit circle.
    for (int i = 0; i < n; ++i) m.a[static_cast<size_t>(i)] *= std::pow(0.95, i + 1);
    cost = oe_cost(m, chans, n_est);
  }
  double lambda = 1e-3;
  std::vector<double> yhat;
  Eigen::MatrixXd psi;  // kept from call to call: a long record's are megabytes
  Eigen::VectorXd e;
  const auto gradient = [&](const TransferModel& at, Eigen::MatrixXd& JtJ, Eigen::VectorXd& Jte) {
    JtJ = Eigen::MatrixXd::Zero(2 * n, 2 * n);
    Jte = Eigen::VectorXd::Zero(2 * n);
    for (size_t c = 0; c < chans.size(); ++c) {
      simulate_with_gradient(at, chans[c].u, n_est[c], yhat, &psi);
      e.resize(static_cast<Eigen::Index>(n_est[c]));
      for (std::size_t k = 0; k < n_est[c]; ++k) e(static_cast<Eigen::Index>(k)) = chans[c].y[k] - yhat[k];
      // Column by column: psi has 2n columns and up to a million rows, where a general matrix
      // product spends its time packing the operands.
      for (Eigen::Index p = 0; p < 2 * n; ++p) {
        for (Eigen::Index q = p; q < 2 * n; ++q) JtJ(p, q) += psi.col(p).dot(psi.col(q));
        Jte(p) += psi.col(p).dot(e);
      }
    }
    JtJ.triangularView<Eigen::StrictlyLower>() = JtJ.transpose();
  };
  Eigen::MatrixXd JtJ;
  Eigen::VectorXd Jte;
  for (f.iterations = 0; f.iterations < max_iterations; ++f.iterations) {
    gradient(m, JtJ, Jte);
    bool improved = false;
    for (int attempt = 0; attempt < 30 && !improved; ++attempt) {
      Eigen::MatrixXd Aug = JtJ;
      Aug.diagonal() += lambda * JtJ.diagonal().cwiseMax(1e-12);
      const Eigen::VectorXd step = Aug.ldlt().solve(Jte);
      const TransferModel trial = from_theta(theta_of(m) + step, n, m.delay);
      const double trial_cost = stable(trial) ? oe_cost(trial, chans, n_est) : std::numeric_limits<double>::infinity();
      if (trial_cost < cost) {
        const double relative = (cost - trial_cost) / std::max(cost, 1e-300);
        m = trial;
        cost = trial_cost;
        lambda = std::max(lambda / 10.0, 1e-12);
        improved = true;
        if (relative < 1e-12 || step.norm() <= 1e-12 * (1.0 + theta_of(m).norm())) f.converged = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) f.converged = true;  // no step lowers the cost: a minimum (to round-off)
    if (f.converged) break;
  }
  gradient(m, JtJ, Jte);
  f.jtj = JtJ;
  f.oe = m;
  f.cost_oe = cost;
  return f;
}

// The squared output error over the validation part of every channel, the model simulated from
// the input alone over the whole record.
double validation_cost(const TransferModel& m, const std::vector<Channel>& chans,
                       const std::vector<std::size_t>& n_est) {
  double v = 0.0;
  for (size_t c = 0; c < chans.size(); ++c) {
    const std::vector<double> yhat = simulate(m, chans[c].u);
    for (std::size_t k = n_est[c]; k < yhat.size(); ++k) v += (chans[c].y[k] - yhat[k]) * (chans[c].y[k] - yhat[k]);
  }
  return std::isfinite(v) ? v : std::numeric_limits<double>::infinity();
}

// Standard errors sigma (diag (J'J)^-1)^(1/2), sigma^2 = cost / (N - k); a direction J'J does not
// see (singular) has an infinite standard error.
std::vector<double> standard_errors(const Eigen::MatrixXd& jtj, double cost, std::size_t samples) {
  const auto k = static_cast<std::size_t>(jtj.rows());
  const double sigma2 = cost / static_cast<double>(samples > k ? samples - k : 1);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(jtj);
  const Eigen::VectorXd ev = es.eigenvalues();
  const double floor = 1e-14 * std::max(ev.cwiseAbs().maxCoeff(), 1e-300);
  std::vector<double> se(k);
  for (std::size_t i = 0; i < k; ++i) {
    double var = 0.0;
    for (Eigen::Index j = 0; j < ev.size(); ++j) {
      const double vij = es.eigenvectors()(static_cast<Eigen::Index>(i), j);
      if (ev(j) <= floor) {
        if (std::abs(vij) > 1e-9) var = std::numeric_limits<double>::infinity();
        continue;
      }
      var += vij * vij / ev(j);
    }
    se[i] = std::sqrt(sigma2 * var);
  }
  return se;
}

std::string pole_text(std::complex<double> z) {
  if (std::abs(z.imag()) <= 1e-12 * std::max(1.0, std::abs(z))) return num(z.real());
  return num(z.real()) + (z.imag() < 0 ? " - " : " + ") + num(std::abs(z.imag())) + "j";
}

// Roots of c0 x^m + c1 x^(m-1) + ... + cm (leading zeros dropped).
Eigen::VectorXcd roots(std::vector<double> c) {
  while (!c.empty() && c.front() == 0.0) c.erase(c.begin());
  const int m = static_cast<int>(c.size()) - 1;
  if (m < 1) return Eigen::VectorXcd(0);
  Eigen::MatrixXd comp = Eigen::MatrixXd::Zero(m, m);
  for (int i = 0; i < m; ++i) comp(0, i) = -c[static_cast<size_t>(i + 1)] / c[0];
  for (int i = 1; i < m; ++i) comp(i, i - 1) = 1.0;
  return comp.eigenvalues();
}

// The numerator of C (sI - A)^-1 B, highest power first (Faddeev-LeVerrier:
// adj(sI - A) = sum_k M_k s^(n-1-k), M_0 = I, M_k = A M_(k-1) + c_k I, c_k = -tr(A M_(k-1)) / k).
std::vector<double> numerator(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C) {
  const Eigen::Index n = A.rows();
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(n, n);
  std::vector<double> num_coeffs;
  for (Eigen::Index k = 1; k <= n; ++k) {
    num_coeffs.push_back((C * M * B)(0, 0));
    const double ck = -(A * M).trace() / static_cast<double>(k);
    M = A * M + ck * Eigen::MatrixXd::Identity(n, n);
  }
  return num_coeffs;
}

}  // namespace

std::vector<double> simulate(const TransferModel& m, const std::vector<double>& u) {
  std::vector<double> yhat;
  simulate_with_gradient(m, u, u.size(), yhat, nullptr);
  return yhat;
}

double fit_percent(const std::vector<double>& y, const std::vector<double>& yhat, std::size_t from, std::size_t to) {
  double mean = 0.0;
  for (std::size_t k = from; k < to; ++k) mean += y[k];
  mean /= static_cast<double>(to - from);
  double err = 0.0, spread = 0.0;
  for (std::size_t k = from; k < to; ++k) {
    err += (y[k] - yhat[k]) * (y[k] - yhat[k]);
    spread += (y[k] - mean) * (y[k] - mean);
  }
  return 100.0 * (1.0 - std::sqrt(err) / std::sqrt(spread));
}

MotorModelParams state_space_of(const TransferModel& m, double Ts_s, std::string* basis) {
  const int n = m.order;
  // Observable canonical form of B(z) / A(z): x1 = y, C = [1 0 ...].
  MotorModelParams d;
  d.G = Eigen::MatrixXd::Zero(n, n);
  d.H.resize(n, 1);
  for (int i = 0; i < n; ++i) {
    d.G(i, 0) = -m.a[static_cast<size_t>(i)];
    if (i + 1 < n) d.G(i, i + 1) = 1.0;
    d.H(i, 0) = m.b[static_cast<size_t>(i)];
  }
  d.C = Eigen::MatrixXd::Zero(1, n);
  d.C(0, 0) = 1.0;
  d.D = Eigen::MatrixXd::Zero(1, 1);
  d.Ts_s = Ts_s;
  // The paper's basis: z = O x with O the observability matrix of the continuous equivalent.
  Eigen::MatrixXd O(n, n);
  try {
    const ContinuousMotorModel c = continuous_equivalent(d);
    Eigen::RowVectorXd row = d.C;
    for (int i = 0; i < n; ++i) {
      O.row(i) = row;
      row = row * c.A;
    }
    if (basis) *basis = "continuous: x1 = wheel speed, x(i+1) = d x(i)/dt - (its direct input)";
  } catch (const std::invalid_argument& e) {
    Eigen::RowVectorXd row = d.C;
    for (int i = 0; i < n; ++i) {
      O.row(i) = row;
      row = row * d.G;
    }
    if (basis)
      *basis = std::string("discrete: x1 = wheel speed, x(i+1) = x(i) one tick later (no continuous equivalent: ") +
               e.what() + ")";
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(O);
  MotorModelParams out = d;
  out.G = O * d.G * lu.inverse();
  out.H = O * d.H;
  out.C = d.C * lu.inverse();
  return out;
}

std::vector<double> step_response(const MotorModelParams& m, std::size_t samples) {
  MotorModel motor(m);
  std::vector<double> y;
  for (std::size_t k = 0; k < samples; ++k) {
    y.push_back(motor.output(1.0));
    motor.advance(1.0);
  }
  return y;
}

std::string dynamics_text(const MotorModelParams& m) {
  const MotorResponseSummary s = summarise(m);
  const auto is_real = [](std::complex<double> p) { return std::abs(p.imag()) <= 1e-9 * std::max(1.0, std::abs(p)); };
  const auto list = [&](const Eigen::VectorXcd& v, bool continuous) {
    std::string out;
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      const std::complex<double> p = v(i);
      if (!is_real(p) && p.imag() < 0.0) continue;  // one of each conjugate pair
      out += out.empty() ? "" : ", ";
      if (!continuous)
        out += is_real(p) ? num(p.real()) : num(p.real()) + " +- " + num(p.imag()) + "j";
      else if (!is_real(p))
        out += "wn " + num(std::abs(p)) + " rad/s zeta " + num(-p.real() / std::abs(p));
      else if (p.real() == 0.0)
        out += "integrator";
      else
        out += "tau " + num(-1.0 / p.real()) + " s";
    }
    return out.empty() ? std::string("none") : out;
  };
  const auto zeros_of = [](const std::vector<double>& c) {
    Eigen::VectorXcd z = roots(c);
    return z;
  };
  try {
    const ContinuousMotorModel c = continuous_equivalent(m);
    const Eigen::VectorXcd zeros = zeros_of(numerator(c.A, c.B, c.C));
    std::string z;
    // A zero beyond 1e6 / Ts (1e8 1/s at 10 ms) is round-off of a model without one (its effect on
    // the step response is below 1e-6 of the output's rate): named, not listed.
    int far = 0;
    for (Eigen::Index i = 0; i < zeros.size(); ++i) {
      if (std::abs(zeros(i)) > 1e6 / m.Ts_s) {
        ++far;
        continue;
      }
      if (!is_real(zeros(i)) && zeros(i).imag() < 0.0) continue;
      z += (z.empty() ? "" : ", ") + std::string(is_real(zeros(i))
                                                     ? num(zeros(i).real())
                                                     : num(zeros(i).real()) + " +- " + num(zeros(i).imag()) + "j");
    }
    if (z.empty()) z = "none";
    if (far) z += " (" + std::to_string(far) + " beyond " + num(1e6 / m.Ts_s) + " 1/s)";
    return "poles " + list(s.poles_s, true) + "; zeros (s) " + z + "; DC gain " + num(s.dc_gain);
  } catch (const std::invalid_argument&) {
    const Eigen::VectorXcd zeros = zeros_of(numerator(m.G, m.H, m.C));
    return "poles (z) " + list(s.poles_z, false) + "; zeros (z) " + list(zeros, false) + "; DC gain " + num(s.dc_gain) +
           " (discrete only: no continuous-time equivalent)";
  }
}

Identified identify(const std::vector<Channel>& chans, const IdentifyOptions& o) {
  const bool search_order = o.order == -1;
  if (!search_order && (o.order < 1 || o.order > 3))
    throw std::invalid_argument("order: expected 1, 2 or 3, got " + std::to_string(o.order));
  if (o.structure == IdentifyOptions::Structure::kSecondOrder && o.order != 2 && !search_order)
    throw std::invalid_argument("order: the second_order structure has order 2, got " + std::to_string(o.order));
  if (o.delay < -1 || o.delay > 50) throw std::invalid_argument("delay: expected 0 to 50 ticks or auto");
  if (!(o.estimation_fraction > 0.0 && o.estimation_fraction < 1.0))
    throw std::invalid_argument("estimation fraction: expected a number in (0, 1), got " + num(o.estimation_fraction));
  if (chans.empty()) throw std::invalid_argument("no channel to identify");
  std::vector<int> orders = {o.order};
  if (o.structure == IdentifyOptions::Structure::kSecondOrder)
    orders = {2};
  else if (search_order)
    orders = {1, 2, 3};
  const auto need_for = [](int n) { return kSamplesPerParameter * static_cast<std::size_t>(2 * n); };
  std::vector<std::size_t> n_est;
  for (const auto& c : chans) {
    if (c.u.size() != c.y.size()) throw std::invalid_argument(c.name + ": input and output differ in length");
    const auto est = static_cast<std::size_t>(std::floor(o.estimation_fraction * static_cast<double>(c.u.size())));
    const std::size_t need = need_for(orders.front());
    if (est < need || c.u.size() - est < need)
      throw std::invalid_argument(c.name + ": too short: " + std::to_string(c.u.size()) + " samples, split " +
                                  std::to_string(est) + " / " + std::to_string(c.u.size() - est) + "; order " +
                                  std::to_string(orders.front()) + " needs at least " + std::to_string(need) +
                                  " in each part (" + std::to_string(kSamplesPerParameter) + " per parameter)");
    // A constant input carries no information about the dynamics.
    const auto [umin, umax] = std::minmax_element(c.u.begin(), c.u.begin() + static_cast<std::ptrdiff_t>(est));
    if (!(*umax - *umin > 1e-9 * std::max(1.0, std::abs(*umax))))
      throw std::invalid_argument(c.name + ": the input is constant (" + num(*umin) +
                                  ") over the estimation part: not exciting, nothing to identify");
    const auto [ymin, ymax] = std::minmax_element(c.y.begin(), c.y.end());
    if (!(*ymax - *ymin > 0.0))
      throw std::invalid_argument(c.name + ": the output is constant (" + num(*ymin) + "): the wheel did not move");
    n_est.push_back(est);
  }
  std::size_t n_val = 0, n_est_total = 0;
  double val_square = 0.0, val_spread = 0.0;
  for (size_t c = 0; c < chans.size(); ++c) {
    n_est_total += n_est[c];
    double mean = 0.0;
    for (std::size_t k = n_est[c]; k < chans[c].y.size(); ++k) mean += chans[c].y[k];
    mean /= static_cast<double>(chans[c].y.size() - n_est[c]);
    for (std::size_t k = n_est[c]; k < chans[c].y.size(); ++k) {
      val_square += chans[c].y[k] * chans[c].y[k];
      val_spread += (chans[c].y[k] - mean) * (chans[c].y[k] - mean);
      ++n_val;
    }
  }
  // Errors below 1e-6 of the output's rms are round-off (or the log's text): all equal.
  const double cost_floor = 1e-12 * val_square;

  Identified r;
  r.order_searched = search_order && o.structure == IdentifyOptions::Structure::kFree;
  r.delay_searched = o.delay < 0;
  const int d_from = o.delay < 0 ? 0 : o.delay, d_to = o.delay < 0 ? kMaxAutoDelay : o.delay;
  FreeFit best;
  // The chosen candidate by index: r.candidates grows (and moves) as the search goes.
  constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  std::size_t chosen = kNone;
  ArxSolution first_refused;
  bool any_refused = false;
  // One candidate: its status, and when fitted its criterion (and the fit, into `fit`).
  const auto evaluate = [&](int n, int d, FreeFit& fit) {
    Candidate c;
    c.order = n;
    c.delay = d;
    bool short_record = false;
    for (size_t i = 0; i < chans.size(); ++i)
      short_record = short_record || n_est[i] < need_for(n) || chans[i].u.size() - n_est[i] < need_for(n);
    if (short_record) {
      c.status = Candidate::Status::kTooShort;
      return c;
    }
    const ArxSolution s = arx(chans, n_est, n, d);
    c.rank = static_cast<long>(s.rank);
    if (s.rank < 2 * n) {
      c.status = Candidate::Status::kRankDeficient;
      if (!any_refused) first_refused = s;
      any_refused = true;
      return c;
    }
    fit = fit_free(s, chans, n_est, o.max_iterations);
    c.validation_cost = validation_cost(fit.oe, chans, n_est);
    const double v = std::max(c.validation_cost, cost_floor);
    c.criterion = static_cast<double>(n_val) * std::log(v / static_cast<double>(n_val)) +
                  2.0 * n * std::log(static_cast<double>(n_val));
    c.fit_validation_pct = 100.0 * (1.0 - std::sqrt(c.validation_cost) / std::sqrt(val_spread));
    return c;
  };
  for (int n : orders) {
    for (int d = d_from; d <= d_to; ++d) {
      FreeFit f;
      const Candidate c = evaluate(n, d, f);
      r.candidates.push_back(c);
      if (c.status != Candidate::Status::kFitted) continue;
      // Ties (to 1e-9 of the criterion) go to the earlier candidate: fewer parameters, then less delay.
      const double to_beat = chosen == kNone ? 0.0 : r.candidates[chosen].criterion;
      if (chosen == kNone || c.criterion < to_beat - 1e-9 * std::abs(to_beat)) {
        best = std::move(f);
        chosen = r.candidates.size() - 1;
      }
    }
  }
  if (chosen == kNone) {
    const int n = orders.front();
    const Eigen::Index rank = first_refused.rank;
    throw std::invalid_argument(chans.front().name + ": the data do not determine an order-" + std::to_string(n) +
                                " model (least-squares rank " + std::to_string(rank) + " < " + std::to_string(2 * n) +
                                "): the input is not exciting enough (use prbs or "
                                "multisine), or the system is of lower order (noise-free data of an order-" +
                                std::to_string(rank / 2) + " system): try --order " +
                                std::to_string(std::max(1, static_cast<int>(rank / 2))));
  }
  r.arx = best.arx;
  r.cost_arx = best.cost_arx;
  r.oe = best.oe;
  r.cost_oe = best.cost_oe;
  r.iterations = best.iterations;
  r.converged = best.converged;
  const TransferModel& m = r.oe;
  const int n = m.order;
  r.model = state_space_of(m, o.Ts_s, &r.basis);
  r.summary = summarise(r.model);
  {
    const Eigen::VectorXd theta = theta_of(m);
    const std::vector<double> se = standard_errors(best.jtj, r.cost_oe, n_est_total);
    for (int i = 0; i < 2 * n; ++i)
      r.parameters.push_back({(i < n ? "a" : "b") + std::to_string(i % n + 1), theta(i), se[static_cast<size_t>(i)],
                              !(se[static_cast<size_t>(i)] > 0.5 * std::abs(theta(i)))});
  }
  if (o.structure == IdentifyOptions::Structure::kSecondOrder) {
    // From the free fit's wn, zeta and DC gain: close to the constrained optimum.
    Eigen::Vector3d p(r.summary.wn_radps, r.summary.zeta, r.summary.dc_gain);
    if (!(p(0) > 0.0 && p(0) * o.Ts_s < 3.0) || !(p(1) >= 0.0 && p(1) < 5.0) || !std::isfinite(p(2)))
      p = Eigen::Vector3d(0.5 / o.Ts_s, 0.5, 1.0);
    int iterations = 0;
    Eigen::Matrix3d jtj;
    p = fit_second_order(p, chans, n_est, m.delay, o.Ts_s, o.max_iterations, iterations, r.cost_oe, jtj);
    r.iterations += iterations;
    r.second_order = SecondOrderMotor{p(0), p(1), p(2)};
    r.model = held_second_order(p, o.Ts_s);
    r.basis = "continuous: x1 = wheel speed, x2 = d x1/dt (second-order structure, no zero)";
    r.summary = summarise(r.model);
    const std::vector<double> se = standard_errors(jtj, r.cost_oe, n_est_total);
    const char* names[] = {"wn_radps", "zeta", "dc_gain"};
    r.parameters.clear();
    for (int i = 0; i < 3; ++i)
      r.parameters.push_back(
          {names[i], p(i), se[static_cast<size_t>(i)], !(se[static_cast<size_t>(i)] > 0.5 * std::abs(p(i)))});
  }
  for (size_t c = 0; c < chans.size(); ++c) {
    ChannelResult cr;
    cr.name = chans[c].name;
    cr.estimation_samples = n_est[c];
    cr.validation_samples = chans[c].u.size() - n_est[c];
    cr.y_simulated = o.structure == IdentifyOptions::Structure::kSecondOrder
                         ? simulate_state_space(r.model, chans[c].u, m.delay, chans[c].u.size())
                         : simulate(m, chans[c].u);
    cr.fit_estimation_pct = fit_percent(chans[c].y, cr.y_simulated, 0, n_est[c]);
    cr.fit_validation_pct = fit_percent(chans[c].y, cr.y_simulated, n_est[c], chans[c].u.size());
    r.channels.push_back(std::move(cr));
  }

  // ---- what the data do not support ----
  // Each mode's share of the impulse response h(k) = C G^(k-1) H = sum_i R_i p_i^(k-1), by its l1
  // norm |R_i| / (1 - |p_i|), R_i = (C v_i)(w_i' H) from G = V diag(p) V^-1.
  const Eigen::EigenSolver<Eigen::MatrixXd> eig(r.model.G);
  const Eigen::VectorXcd poles = eig.eigenvalues();
  r.summary.poles_z = poles;  // the same eigenvalues, in the order the shares are in
  for (Eigen::Index i = 0; i < poles.size(); ++i) r.summary.poles_s(i) = std::log(poles(i)) / o.Ts_s;
  {
    const Eigen::MatrixXcd V = eig.eigenvectors();
    const Eigen::MatrixXcd W = V.inverse();
    std::vector<double> weight;
    double total = 0.0;
    for (Eigen::Index i = 0; i < poles.size(); ++i) {
      const std::complex<double> R = (r.model.C.cast<std::complex<double>>() * V.col(i))(0, 0) *
                                     (W.row(i) * r.model.H.cast<std::complex<double>>())(0, 0);
      const double w =
          std::abs(poles(i)) < 1.0 ? std::abs(R) / (1.0 - std::abs(poles(i))) : std::numeric_limits<double>::infinity();
      weight.push_back(w);
      total += w;
    }
    for (double w : weight) r.mode_share.push_back(std::isfinite(total) && total > 0.0 ? w / total : 1.0);
  }
  const std::string lower = n > 1 ? " (an order-" + std::to_string(n - 1) +
                                        " model with one more tick of delay "
                                        "may be what it is)"
                                  : "";
  const std::string advice = r.order_searched ? "" : "; with --order given, compare the search (no --order)";
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    const std::complex<double> p = poles(i);
    const bool real = std::abs(p.imag()) <= 1e-9 * std::max(1.0, std::abs(p));
    if (!real && p.imag() < 0.0) continue;
    const std::string where = "pole z = " + pole_text(p);
    if (std::abs(p) <= kPoleAtZero)
      r.doubts.push_back({Doubt::Kind::kPoleAtZero, where +
                                                        " is at zero: no continuous-time equivalent; it is a one-tick "
                                                        "delay or a mode faster than the sample time" +
                                                        lower + advice});
    else if (real && p.real() > 0.0 && p.real() < kFastPole)
      r.doubts.push_back({Doubt::Kind::kFastPole, where + " (tau " + num(-o.Ts_s / std::log(p.real())) +
                                                      " s < Ts / 3): faster than the data resolve" + lower + advice});
    else if (real && p.real() < 0.0)
      r.doubts.push_back(
          {Doubt::Kind::kNegativeRealPole, where +
                                               " is on the negative real axis: its mode changes sign every tick, no "
                                               "continuous-time motor has it; the order is likely too high" +
                                               advice});
    const double share = r.mode_share[static_cast<size_t>(i)] * (real ? 1.0 : 2.0);
    if (share < kMinModeShare && std::abs(p) > kPoleAtZero)
      r.doubts.push_back({Doubt::Kind::kCancelledPole,
                          where + (real ? "" : " (and its conjugate)") + " carries " + num(100.0 * share) +
                              " % of the impulse response: a near pole-zero cancellation, the data hardly "
                              "determine it; the order is likely too high" +
                              advice});
  }
  std::string undetermined;
  for (const auto& q : r.parameters)
    if (!q.determined)
      undetermined +=
          (undetermined.empty() ? "" : ", ") + q.name + " = " + num(q.value) + " +- " + num(q.standard_error);
  if (!undetermined.empty())
    r.doubts.push_back({Doubt::Kind::kUndetermined,
                        "not determined by the data (standard error above half the value): " + undetermined});
  // A given order or delay is kept, but checked against the whole search: when another pair
  // scores better on the validation data, say so.
  if (chosen != kNone && o.structure == IdentifyOptions::Structure::kFree && (!search_order || o.delay >= 0)) {
    const Candidate& mine = r.candidates[chosen];
    const Candidate* better = nullptr;
    std::vector<Candidate> others;
    for (int n2 = 1; n2 <= 3; ++n2)
      for (int d2 = 0; d2 <= kMaxAutoDelay; ++d2) {
        bool seen = false;
        for (const auto& c : r.candidates) seen = seen || (c.order == n2 && c.delay == d2);
        if (seen) continue;
        FreeFit unused;
        others.push_back(evaluate(n2, d2, unused));
      }
    for (const auto& c : others)
      if (c.status == Candidate::Status::kFitted && c.criterion < mine.criterion - 1e-9 * std::abs(mine.criterion) &&
          (!better || c.criterion < better->criterion))
        better = &c;
    if (better)
      r.doubts.push_back({Doubt::Kind::kSearchPrefersOther,
                          "with the order and delay searched, order " + std::to_string(better->order) + " delay " +
                              std::to_string(better->delay) + " scores better on the validation data (criterion " +
                              num(mine.criterion - better->criterion) + " lower, fit " +
                              num(better->fit_validation_pct) + " % against " + num(mine.fit_validation_pct) +
                              " %): the given " +
                              (search_order   ? "--delay"
                               : o.delay >= 0 ? "--order / --delay"
                                              : "--order") +
                              " may be wrong"});
  }
  return r;
}

}  // namespace trackbench::ident
