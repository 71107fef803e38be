#include "controllers/lqr_design.h"

#include <gtest/gtest.h>

#include <cmath>

#include "controllers/lqr_report.h"
#include "kinematic_sim.h"

namespace trackbench {
namespace {

using testing::paper_motor;

TEST(ServoLqr, ReproducesThePapersPrintedGainFromQAndR) {
  const MotorModelParams motor = paper_motor();
  const ServoGains g = design_servo_lqr(motor, motor.C, 0.98, 30.2);
  // Second entry: the paper prints 0.01, two decimals, so half a unit of the last digit is 5e-3.
  EXPECT_NEAR(g.K_state(1), kPaperPrintedK[1], 5e-3);
  // First entry: the paper prints -0.7824; from the printed G and H we get -0.78209. The printed
  // model itself is rounded to 4 decimals (G12 = 0.0084 has two significant digits), and K1 is
  // sensitive to that rounding: the tolerance is the first-order effect of moving each printed entry
  // of G and H by half a unit of its last digit (5e-5), computed here, about 5.8e-4. A tolerance of
  // 5e-5 is not achievable from the printed model: -0.78209 rounds to -0.7821.
  double rounding_bound = 0.0;
  for (int which = 0; which < 6; ++which) {
    MotorModelParams m = motor;
    if (which < 4) m.G(which / 2, which % 2) += 5e-5;
    else m.H(which - 4, 0) += 5e-5;
    rounding_bound += std::abs(design_servo_lqr(m, m.C, 0.98, 30.2).K_state(0) - g.K_state(0));
  }
  EXPECT_GT(rounding_bound, 3e-4);  // the bound is not vacuous: see the comment above
  EXPECT_NEAR(g.K_state(0), kPaperPrintedK[0], rounding_bound);
  // And our own value pinned, so that a change in the solver or the augmentation shows.
  EXPECT_NEAR(g.K_state(0), -0.782091, 5e-6);
  EXPECT_NEAR(g.K_state(1), 0.0099868, 5e-7);
}

TEST(ServoLqr, ReportsTheIntegralGainThePaperOmits) {
  const MotorModelParams motor = paper_motor();
  const ServoGains g = design_servo_lqr(motor, motor.C, 0.98, 30.2);
  // u = -K x + K_I v: positive K_I, since v accumulates r - y.
  EXPECT_NEAR(g.K_integral, 0.0142687, 5e-7);
  for (Eigen::Index i = 0; i < g.closed_loop_poles.size(); ++i) EXPECT_LT(std::abs(g.closed_loop_poles(i)), 1.0);
  EXPECT_LT(g.residual, 1e-9);
}

TEST(ServoLqr, RejectsThePrintedOutputRowWhichHasZeroDcGain) {
  // With C = [0 1] the output returns to zero at steady state: the integrator of r - y is a mode at
  // z = 1 that the input cannot move, and no servo exists.
  MotorModelParams motor = paper_motor();
  motor.C << 0.0, 1.0;
  try {
    design_servo_lqr(motor, motor.C, 0.98, 30.2);
    ADD_FAILURE() << "expected a RiccatiError";
  } catch (const RiccatiError& e) {
    EXPECT_NE(std::string(e.what()).find("not stabilisable"), std::string::npos) << e.what();
  }
}

TEST(TrackingLqr, ErrorModelIsNotStabilisableAtStandstill) {
  // At v_r = 0 = omega_r the lateral error has no input: e_y' = 0.
  EXPECT_THROW(design_tracking_lqr(0.0, 0.0, 0.01, Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Identity(2, 2)),
               RiccatiError);
}

TEST(TrackingLqr, GainStabilisesTheDiscretisedErrorModelOnThePaperCircle) {
  const double v_r = 2.0 * M_PI / 200.0, omega_r = 2.0 * M_PI / 200.0;
  const TrackingGains g = design_tracking_lqr(v_r, omega_r, 0.01, 0.98 * Eigen::MatrixXd::Identity(3, 3),
                                              30.2 * Eigen::MatrixXd::Identity(2, 2));
  ASSERT_EQ(g.K.rows(), 2);
  ASSERT_EQ(g.K.cols(), 3);
  for (Eigen::Index i = 0; i < 3; ++i) EXPECT_LT(std::abs(g.closed_loop_poles(i)), 1.0);
  // Signs a tracking law must have: speed up when the reference is ahead (K00 > 0), turn left when
  // it is to the left or the heading error is positive (K11, K12 > 0).
  EXPECT_GT(g.K(0, 0), 0.0);
  EXPECT_GT(g.K(1, 1), 0.0);
  EXPECT_GT(g.K(1, 2), 0.0);
  // For an integrator with q = 0.98, r = 30.2 the continuous-time gain is sqrt(q / r) = 0.180 1/s;
  // the along-track gain at this slow speed is close to it (the coupling by omega_r is weak).
  EXPECT_NEAR(g.K(0, 0), std::sqrt(0.98 / 30.2), 0.02);
}

}  // namespace
}  // namespace trackbench
