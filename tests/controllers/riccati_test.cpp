#include "controllers/riccati.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace trackbench {
namespace {

using Eigen::MatrixXd;

TEST(Riccati, ScalarDareMatchesTheClosedForm) {
  // a = 2, b = 1, q = 1, r = 1. The scalar DARE S = a^2 S - a^2 b^2 S^2 / (b^2 S + r) + q becomes
  // b^2 S^2 + (r - q b^2 - a^2 r) S - q r = 0, i.e. S^2 - 4 S - 1 = 0, S = 2 + sqrt(5) = 4.2360680,
  // and K = a b S / (b^2 S + r) = 2 S / (S + 1) = 1.6180340 (the golden ratio).
  const MatrixXd a = MatrixXd::Constant(1, 1, 2.0), one = MatrixXd::Constant(1, 1, 1.0);
  const DareSolution sol = solve_dare(a, one, one, one);
  EXPECT_NEAR(sol.S(0, 0), 2.0 + std::sqrt(5.0), 1e-12);
  EXPECT_NEAR(sol.K(0, 0), (1.0 + std::sqrt(5.0)) / 2.0, 1e-12);
}

// Random A scaled to a chosen spectral radius, random B, Q = M M' + 0.1 I, R = N N' + 0.1 I.
void check_random_systems(double radius, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto random = [&](Eigen::Index rows, Eigen::Index cols) {
    MatrixXd m(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i)
      for (Eigen::Index j = 0; j < cols; ++j) m(i, j) = normal(rng);
    return m;
  };
  for (int trial = 0; trial < 25; ++trial) {
    const Eigen::Index n = 1 + trial % 6, m = 1 + trial % 3;
    MatrixXd A = random(n, n);
    A *= radius / spectral_radius(A);
    const MatrixXd B = random(n, m);
    const MatrixXd Mq = random(n, n), Mr = random(m, m);
    const MatrixXd Q = Mq * Mq.transpose() + 0.1 * MatrixXd::Identity(n, n);
    const MatrixXd R = Mr * Mr.transpose() + 0.1 * MatrixXd::Identity(m, m);
    SCOPED_TRACE("trial " + std::to_string(trial) + ", n = " + std::to_string(n) + ", m = " + std::to_string(m));
    const DareSolution sol = solve_dare(A, B, Q, R);
    // Relative residual (controllers/riccati.h): round-off is ~1e-15 relative, so 1e-9 leaves
    // six orders of magnitude for ill-conditioned draws.
    EXPECT_LT(dare_residual(A, B, Q, R, sol.S), 1e-9);
    EXPECT_LT(spectral_radius(A - B * sol.K), 1.0);
  }
}

TEST(Riccati, ResidualIsBelow1e9OnRandomStableSystems) { check_random_systems(0.7, 20260101u); }

TEST(Riccati, ResidualIsBelow1e9OnRandomUnstableSystems) { check_random_systems(1.8, 20260102u); }

void expect_error(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                  const std::string& fragment) {
  try {
    solve_dare(A, B, Q, R);
    ADD_FAILURE() << "expected a RiccatiError containing \"" << fragment << "\"";
  } catch (const RiccatiError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(Riccati, RejectsAPairWhoseUnstableModeBCannotReach) {
  MatrixXd A(2, 2);
  A << 2.0, 0.0, 0.0, 0.5;
  MatrixXd B(2, 1);
  B << 0.0, 1.0;
  expect_error(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1),
               "not stabilisable: eigenvalue 2 + 0i of A (|z| = 2)");
}

TEST(Riccati, RejectsMatricesOfTheWrongSize) {
  expect_error(MatrixXd::Identity(2, 2), MatrixXd::Ones(3, 1), MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1),
               "B: expected 2 x m (m >= 1), got 3 x 1");
  expect_error(MatrixXd::Identity(2, 2), MatrixXd::Ones(2, 1), MatrixXd::Identity(3, 3), MatrixXd::Identity(1, 1),
               "Q: expected 2 x 2, got 3 x 3");
}

TEST(Riccati, RejectsNonFiniteEntries) {
  MatrixXd A = MatrixXd::Identity(2, 2);
  A(0, 1) = std::nan("");
  expect_error(A, MatrixXd::Ones(2, 1), MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1),
               "A: entries must be finite");
}

TEST(Riccati, RejectsAnInputWeightThatIsNotPositiveDefinite) {
  expect_error(MatrixXd::Identity(1, 1), MatrixXd::Ones(1, 1), MatrixXd::Identity(1, 1),
               MatrixXd::Constant(1, 1, -1.0), "R: must be positive definite");
}

TEST(Riccati, ReportsNoStabilisingSolutionWhenAMarginalModeIsUnweighted) {
  // x(k+1) = x(k) + u(k) with Q = 0: doing nothing costs nothing, S = 0, K = 0, and the closed loop
  // keeps its pole at z = 1.
  const MatrixXd one = MatrixXd::Identity(1, 1);
  expect_error(one, one, MatrixXd::Zero(1, 1), one, "does not stabilise");
}

TEST(ZohDiscretisation, DoubleIntegratorMatchesTheClosedForm) {
  // x'' = u: Ad = [1 dt; 0 1], Bd = [dt^2 / 2; dt].
  MatrixXd Ac(2, 2);
  Ac << 0.0, 1.0, 0.0, 0.0;
  MatrixXd Bc(2, 1);
  Bc << 0.0, 1.0;
  const double dt = 0.1;
  const DiscreteLinearSystem d = zoh_discretize(Ac, Bc, dt);
  MatrixXd Ad(2, 2);
  Ad << 1.0, dt, 0.0, 1.0;
  MatrixXd Bd(2, 1);
  Bd << dt * dt / 2.0, dt;
  EXPECT_LT((d.A - Ad).norm(), 1e-14);
  EXPECT_LT((d.B - Bd).norm(), 1e-14);
}

TEST(ZohDiscretisation, SecondOrderSpeedResponseGivesThePapersMotorModel) {
  // paper-notes: the motor is the 10 ms ZOH of wn^2 / (s^2 + 2 zeta wn s + wn^2) with wn = 87.7 rad/s,
  // zeta = 0.049. wn and zeta are known to 3 and 2 digits only (zeta +-1 %), which moves the entries
  // by up to 5.9e-4 relative (G22: 0.57724 against the printed 0.5769), so 1e-3 relative.
  const double wn = 87.7, zeta = 0.049;
  MatrixXd Ac(2, 2);
  Ac << 0.0, 1.0, -wn * wn, -2.0 * zeta * wn;
  MatrixXd Bc(2, 1);
  Bc << 0.0, wn * wn;
  const DiscreteLinearSystem d = zoh_discretize(Ac, Bc, 0.01);
  MatrixXd G(2, 2);
  G << 0.6494, 0.0084, -64.6204, 0.5769;
  MatrixXd H(2, 1);
  H << 0.3506, 64.6204;
  for (Eigen::Index i = 0; i < 2; ++i) {
    for (Eigen::Index j = 0; j < 2; ++j) EXPECT_NEAR(d.A(i, j), G(i, j), 1e-3 * std::abs(G(i, j))) << i << j;
    EXPECT_NEAR(d.B(i, 0), H(i, 0), 1e-3 * std::abs(H(i, 0))) << i;
  }
}

TEST(ZohDiscretisation, RejectsANonPositivePeriod) {
  EXPECT_THROW(zoh_discretize(MatrixXd::Identity(1, 1), MatrixXd::Ones(1, 1), 0.0), RiccatiError);
}

}  // namespace
}  // namespace trackbench
