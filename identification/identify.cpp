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
void simulate_with_gradient(const TransferModel& m, const std::vector<double>& u, std::size_t samples,
                            std::vector<double>& yhat, Eigen::MatrixXd* psi) {
  const int n = m.order;
  yhat.assign(samples, 0.0);
  if (psi) psi->setZero(static_cast<Eigen::Index>(samples), 2 * n);
  for (std::size_t k = 0; k < samples; ++k) {
    const auto kk = static_cast<std::ptrdiff_t>(k);
    double y = 0.0;
    for (int i = 1; i <= n; ++i)
      y += -m.a[static_cast<size_t>(i - 1)] * value_at(yhat, kk - i) +
           m.b[static_cast<size_t>(i - 1)] * value_at(u, kk - i - m.delay);
    yhat[k] = y;
    if (!psi) continue;
    // A(q) psi = the regressor of the parameter: -yhat(k-i) for a_i, u(k-i-d) for b_i.
    for (int p = 0; p < 2 * n; ++p) {
      double v = p < n ? -value_at(yhat, kk - (p + 1)) : value_at(u, kk - (p - n + 1) - m.delay);
      for (int j = 1; j <= n; ++j)
        if (kk - j >= 0) v -= m.a[static_cast<size_t>(j - 1)] * (*psi)(kk - j, p);
      (*psi)(kk, p) = v;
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

// Levenberg-Marquardt on (wn, zeta, dc_gain) with central-difference sensitivities.
Eigen::Vector3d fit_second_order(Eigen::Vector3d p, const std::vector<Channel>& chans,
                                 const std::vector<std::size_t>& n_est, int delay, double Ts, int max_iterations,
                                 int& iterations, double& cost) {
  cost = second_order_cost(p, chans, n_est, delay, Ts);
  double lambda = 1e-3;
  for (iterations = 0; iterations < max_iterations; ++iterations) {
    std::size_t rows = 0;
    for (auto n : n_est) rows += n;
    Eigen::MatrixXd J(static_cast<Eigen::Index>(rows), 3);
    Eigen::VectorXd e(static_cast<Eigen::Index>(rows));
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
  return p;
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

Identified identify(const std::vector<Channel>& chans, const IdentifyOptions& o) {
  if (o.order < 1 || o.order > 3)
    throw std::invalid_argument("order: expected 1, 2 or 3, got " + std::to_string(o.order));
  if (o.structure == IdentifyOptions::Structure::kSecondOrder && o.order != 2)
    throw std::invalid_argument("order: the second_order structure has order 2, got " + std::to_string(o.order));
  if (o.delay < -1 || o.delay > 50) throw std::invalid_argument("delay: expected 0 to 50 ticks or auto");
  if (!(o.estimation_fraction > 0.0 && o.estimation_fraction < 1.0))
    throw std::invalid_argument("estimation fraction: expected a number in (0, 1), got " + num(o.estimation_fraction));
  if (chans.empty()) throw std::invalid_argument("no channel to identify");
  const int n = o.order;
  const std::size_t need = kSamplesPerParameter * static_cast<std::size_t>(2 * n);
  std::vector<std::size_t> n_est;
  for (const auto& c : chans) {
    if (c.u.size() != c.y.size()) throw std::invalid_argument(c.name + ": input and output differ in length");
    const auto est = static_cast<std::size_t>(std::floor(o.estimation_fraction * static_cast<double>(c.u.size())));
    if (est < need || c.u.size() - est < need)
      throw std::invalid_argument(c.name + ": too short: " + std::to_string(c.u.size()) + " samples, split " +
                                  std::to_string(est) + " / " + std::to_string(c.u.size() - est) + "; order " +
                                  std::to_string(n) + " needs at least " + std::to_string(need) + " in each part (" +
                                  std::to_string(kSamplesPerParameter) + " per parameter)");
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

  Identified r;
  // Stage 1: least squares, at the given delay or the best of 0..kMaxAutoDelay.
  ArxSolution best;
  best.residual = std::numeric_limits<double>::infinity();
  const int d_from = o.delay < 0 ? 0 : o.delay, d_to = o.delay < 0 ? kMaxAutoDelay : o.delay;
  for (int d = d_from; d <= d_to; ++d) {
    const ArxSolution s = arx(chans, n_est, n, d);
    if (s.rank < 2 * n) {
      if (o.delay >= 0 || d == d_from)
        throw std::invalid_argument(chans.front().name + ": the data do not determine an order-" + std::to_string(n) +
                                    " model (least-squares rank " + std::to_string(s.rank) + " < " +
                                    std::to_string(2 * n) +
                                    "): the input is not exciting enough (use prbs or "
                                    "multisine), or the system is of lower order (noise-free data of an order-" +
                                    std::to_string(s.rank / 2) + " system): try --order " +
                                    std::to_string(std::max(1, static_cast<int>(s.rank / 2))));
      continue;
    }
    if (s.residual < best.residual) best = s;
  }
  r.arx = best.model;
  r.cost_arx = oe_cost(r.arx, chans, n_est);

  // Stage 2: Levenberg-Marquardt on the output error (Marquardt's scaling by diag(J'J)).
  TransferModel m = r.arx;
  double cost = r.cost_arx;
  if (!stable(m)) {
    // An unstable least-squares start cannot be simulated; shrink its poles into the unit circle.
    for (int i = 0; i < n; ++i) m.a[static_cast<size_t>(i)] *= std::pow(0.95, i + 1);
    cost = oe_cost(m, chans, n_est);
  }
  double lambda = 1e-3;
  std::vector<double> yhat;
  for (r.iterations = 0; r.iterations < o.max_iterations; ++r.iterations) {
    Eigen::MatrixXd JtJ = Eigen::MatrixXd::Zero(2 * n, 2 * n);
    Eigen::VectorXd Jte = Eigen::VectorXd::Zero(2 * n);
    for (size_t c = 0; c < chans.size(); ++c) {
      Eigen::MatrixXd psi;
      simulate_with_gradient(m, chans[c].u, n_est[c], yhat, &psi);
      Eigen::VectorXd e(static_cast<Eigen::Index>(n_est[c]));
      for (std::size_t k = 0; k < n_est[c]; ++k) e(static_cast<Eigen::Index>(k)) = chans[c].y[k] - yhat[k];
      JtJ += psi.transpose() * psi;
      Jte += psi.transpose() * e;
    }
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
        if (relative < 1e-12 || step.norm() <= 1e-12 * (1.0 + theta_of(m).norm())) r.converged = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) r.converged = true;  // no step lowers the cost: a minimum (to round-off)
    if (r.converged) break;
  }
  r.oe = m;
  r.cost_oe = cost;
  r.model = state_space_of(m, o.Ts_s, &r.basis);
  r.summary = summarise(r.model);
  if (o.structure == IdentifyOptions::Structure::kSecondOrder) {
    // From the free fit's wn, zeta and DC gain: close to the constrained optimum.
    Eigen::Vector3d p(r.summary.wn_radps, r.summary.zeta, r.summary.dc_gain);
    if (!(p(0) > 0.0 && p(0) * o.Ts_s < 3.0) || !(p(1) >= 0.0 && p(1) < 5.0) || !std::isfinite(p(2)))
      p = Eigen::Vector3d(0.5 / o.Ts_s, 0.5, 1.0);
    int iterations = 0;
    p = fit_second_order(p, chans, n_est, m.delay, o.Ts_s, o.max_iterations, iterations, r.cost_oe);
    r.iterations += iterations;
    r.second_order = SecondOrderMotor{p(0), p(1), p(2)};
    r.model = held_second_order(p, o.Ts_s);
    r.basis = "continuous: x1 = wheel speed, x2 = d x1/dt (second-order structure, no zero)";
    r.summary = summarise(r.model);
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
  return r;
}

}  // namespace trackbench::ident
