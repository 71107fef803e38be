// A condensed linear-MPC QP of the unicycle's tracking error (tests/solvers, bench/solvers).
//
// The error in the reference frame, e = (e_x, e_y, e_theta), linearised about a reference moving
// at (v_r, w_r) and held for dt (Kanayama's error model, forward Euler):
//     e_{k+1} = A e_k + B u_k,  A = [1  w_r dt  0; -w_r dt  1  v_r dt; 0  0  1],  B = [-dt 0; 0 0; 0 -dt],
// with u = (v - v_r, w - w_r). Stacked over the horizon, E = Phi e_0 + Gamma U, and the cost
// sum_k e_{k+1}' Q e_{k+1} + u_k' R u_k (terminal weight P on e_N) is 1/2 U' H U + g' U with
//     H = 2 (Gamma' Qbar Gamma + Rbar),  g = 2 Gamma' Qbar Phi e_0.
// Limits: speed bounds on every u_k (lb <= U <= ub, from |v| <= v_max, |w| <= w_max) and rate
// limits |u_k - u_{k-1}| <= a dt as rows of A (u_{-1} the input applied last tick): n = 2N
// variables, m = 2N rows.
#pragma once

#include <Eigen/Dense>

#include "solvers/dense_qp.h"

namespace trackbench::solvers::testing {

struct UnicycleMpc {
  int horizon = 20;
  double dt = 0.1;              // [s]
  double v_ref = 0.3;           // [m/s]
  double w_ref = 0.3;           // [rad/s]
  double v_max = 0.5;           // [m/s]
  double w_max = 1.0;           // [rad/s]
  double accel_max = 1.0;       // [m/s^2]
  double angular_accel_max = 4.0;  // [rad/s^2]
  Eigen::Vector3d q{1.0, 1.0, 0.5};
  Eigen::Vector2d r{0.1, 0.05};
  double terminal_factor = 10.0;

  Eigen::Matrix3d a() const {
    Eigen::Matrix3d m;
    m << 1, w_ref * dt, 0, -w_ref * dt, 1, v_ref * dt, 0, 0, 1;
    return m;
  }
  Eigen::Matrix<double, 3, 2> b() const {
    Eigen::Matrix<double, 3, 2> m;
    m << -dt, 0, 0, 0, 0, -dt;
    return m;
  }

  // The QP for the error e0 now and the input deviation u_prev applied last tick.
  QpProblem problem(const Eigen::Vector3d& e0, const Eigen::Vector2d& u_prev) const {
    const int N = horizon;
    const int n = 2 * N;
    const Eigen::Matrix3d A = a();
    const Eigen::Matrix<double, 3, 2> B = b();
    Eigen::MatrixXd Phi(3 * N, 3);
    Eigen::MatrixXd Gamma = Eigen::MatrixXd::Zero(3 * N, n);
    Eigen::Matrix3d power = Eigen::Matrix3d::Identity();
    for (int k = 0; k < N; ++k) {
      power = A * power;  // A^(k+1)
      Phi.block(3 * k, 0, 3, 3) = power;
      for (int j = 0; j <= k; ++j) {
        Eigen::Matrix3d apow = Eigen::Matrix3d::Identity();
        for (int t = 0; t < k - j; ++t) apow = A * apow;
        Gamma.block(3 * k, 2 * j, 3, 2) = apow * B;
      }
    }
    Eigen::VectorXd qbar(3 * N);
    for (int k = 0; k < N; ++k) qbar.segment<3>(3 * k) = (k == N - 1 ? terminal_factor : 1.0) * q;
    Eigen::VectorXd rbar(n);
    for (int k = 0; k < N; ++k) rbar.segment<2>(2 * k) = r;
    QpProblem p;
    p.H = 2.0 * (Gamma.transpose() * qbar.asDiagonal() * Gamma);
    p.H.diagonal() += 2.0 * rbar;
    p.H = 0.5 * (p.H + p.H.transpose()).eval();
    p.g = 2.0 * Gamma.transpose() * (qbar.asDiagonal() * (Phi * e0));
    p.lb.resize(n);
    p.ub.resize(n);
    for (int k = 0; k < N; ++k) {
      p.lb.segment<2>(2 * k) << -v_max - v_ref, -w_max - w_ref;
      p.ub.segment<2>(2 * k) << v_max - v_ref, w_max - w_ref;
    }
    p.A = Eigen::MatrixXd::Zero(n, n);
    p.l.resize(n);
    p.u.resize(n);
    const Eigen::Vector2d rate(accel_max * dt, angular_accel_max * dt);
    for (int k = 0; k < N; ++k) {
      for (int c = 0; c < 2; ++c) {
        const int row = 2 * k + c;
        p.A(row, row) = 1.0;
        if (k > 0) p.A(row, row - 2) = -1.0;
        const double offset = k == 0 ? u_prev[c] : 0.0;
        p.l[row] = offset - rate[c];
        p.u[row] = offset + rate[c];
      }
    }
    return p;
  }
};

// The previous solution moved one step along the horizon, its last block repeated: the warm
// start MPC uses (the rate rows' and bounds' duals shifted the same way).
inline QpWarmStart shifted(const QpResult& previous) {
  auto shift = [](const Eigen::VectorXd& v) {
    Eigen::VectorXd out = v;
    const auto n = v.size();
    if (n >= 4) {
      out.head(n - 2) = v.tail(n - 2);
      out.tail(2) = v.tail(2);
    }
    return out;
  };
  return QpWarmStart{shift(previous.x), shift(previous.y), shift(previous.z)};
}

}  // namespace trackbench::solvers::testing
