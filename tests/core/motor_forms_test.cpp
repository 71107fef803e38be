// The motor model in its other forms (issue 10): zero-order hold of continuous models, conversion
// between sample times, the second-order and DC-motor forms.
#include <gtest/gtest.h>

#include <cmath>

#include "core/motor_model.h"

namespace trackbench {
namespace {

const double kPaperG[2][2] = {{0.6494, 0.0084}, {-64.6204, 0.5769}};
const double kPaperH[2] = {0.3506, 64.6204};

MotorModelParams second_order_at_10ms(double wn, double zeta) {
  return discretise_zoh(continuous_model(SecondOrderMotor{wn, zeta, 1.0}), 0.01);
}

TEST(MotorForms, SecondOrderAtPrintedDigitsGivesThreeOfThePaperEntriesToAllFourDecimals) {
  // wn = 87.7 rad/s, zeta = 0.049 (paper-notes) through the zero-order hold at 10 ms:
  // G = [0.649438 0.008401; -64.6107 0.577239], H = [0.350562; 64.6107] (checked with scipy's
  // expm). G11, G12 and H1 round to the printed 0.6494, 0.0084, 0.3506; G21 and H2 come out
  // 0.0097 (0.015 %) below the printed 64.6204 and G22 0.0003 above 0.5769: wn and zeta are
  // themselves printed to three digits, and G21 = -wn^2 Ts (1 - ...) moves 0.11 % per 0.1 rad/s.
  const MotorModelParams m = second_order_at_10ms(87.7, 0.049);
  EXPECT_NEAR(m.G(0, 0), kPaperG[0][0], 5e-5);
  EXPECT_NEAR(m.G(0, 1), kPaperG[0][1], 5e-5);
  EXPECT_NEAR(m.H(0), kPaperH[0], 5e-5);
  EXPECT_NEAR(m.G(1, 0), kPaperG[1][0], 2e-4 * 64.6204);
  EXPECT_NEAR(m.G(1, 1), kPaperG[1][1], 6e-4 * 0.5769);
  EXPECT_NEAR(m.H(1), kPaperH[1], 2e-4 * 64.6204);
  EXPECT_EQ(m.C(0, 0), 1.0);
  EXPECT_EQ(m.C(0, 1), 0.0);
}

TEST(MotorForms, SecondOrderInsideTheRoundingOfWnAndZetaGivesAllSixPaperEntriesToTheirPrintedDigits) {
  // wn = 87.715 rounds to the printed 87.7 and zeta = 0.04916 to 0.049; with them every entry of
  // G and H is within half a unit of the fourth decimal of the paper's (found by a grid search
  // over the rounding intervals; the paper's own poles give wn 87.717, zeta 0.0491).
  const MotorModelParams m = second_order_at_10ms(87.715, 0.04916);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(m.G(i, j), kPaperG[i][j], 5e-5) << i << j;
    EXPECT_NEAR(m.H(i), kPaperH[i], 5e-5) << i;
  }
}

TEST(MotorForms, PaperModelConvertedTo5msAndBackIsTheSameModel) {
  const MotorModelParams paper = paper_motor_model();
  const MotorModelParams half = resample_motor_model(paper, 0.005);
  EXPECT_DOUBLE_EQ(half.Ts_s, 0.005);
  // Two 5 ms steps of the zero-order hold are one 10 ms step: G5^2 = G10, (G5 + I) H5 = H10.
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(2, 2);
  EXPECT_LT((half.G * half.G - paper.G).norm(), 1e-9);
  EXPECT_LT(((half.G + I) * half.H - paper.H).norm(), 1e-9);
  const MotorModelParams back = resample_motor_model(half, 0.01);
  EXPECT_LT((back.G - paper.G).norm(), 1e-9);
  EXPECT_LT((back.H - paper.H).norm(), 1e-9);
  // The same motor: DC gain, natural frequency and damping do not depend on the sample time.
  EXPECT_NEAR(half.dc_gain(), paper.dc_gain(), 1e-9);
  EXPECT_NEAR(summarise(half).wn_radps, summarise(paper).wn_radps, 1e-6);
  EXPECT_NEAR(summarise(half).zeta, summarise(paper).zeta, 1e-9);
}

TEST(MotorForms, SameSampleTimeReturnsTheModelBitForBit) {
  const MotorModelParams paper = paper_motor_model();
  const MotorModelParams same = resample_motor_model(paper, 0.01);
  EXPECT_TRUE((same.G.array() == paper.G.array()).all());
  EXPECT_TRUE((same.H.array() == paper.H.array()).all());
}

TEST(MotorForms, PaperModelIsTheSampleOfWn877Zeta049) {
  // The paper's poles 0.613 +- 0.736j at 10 ms: s = log(z) / Ts, |s| = 87.717, zeta = 0.0491.
  const MotorResponseSummary s = summarise(paper_motor_model());
  EXPECT_NEAR(s.wn_radps, 87.717, 0.01);
  EXPECT_NEAR(s.zeta, 0.0491, 0.0001);
  EXPECT_NEAR(s.dc_gain, 1.0, 1e-3);
}

TEST(MotorForms, ModelWithANegativeRealEigenvalueIsRefusedWithTheReason) {
  // z = -0.5 alternates sign every sample: no continuous system samples to it.
  MotorModelParams m;
  m.G = Eigen::MatrixXd::Constant(1, 1, -0.5);
  m.H = Eigen::MatrixXd::Constant(1, 1, 1.5);
  m.C = Eigen::MatrixXd::Constant(1, 1, 1.0);
  m.D = Eigen::MatrixXd::Zero(1, 1);
  try {
    resample_motor_model(m, 0.005);
    FAIL() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("negative real axis"), std::string::npos) << e.what();
  }
  m.G(0, 0) = 1.0;  // an integrator
  EXPECT_THROW(resample_motor_model(m, 0.005), std::invalid_argument);
}

TEST(MotorForms, DcMotorHasUnitDcGainAndItsVoltageLimitBecomesAnInputLimit) {
  DcMotorParams p;  // the struct's example motor: 2 ohm, 0.5 mH, Kt = Ke = 0.05, N = 20
  // V per rad/s of wheel speed in steady state: N (R b + Kt Ke) / Kt = 20 (2e-5 + 2.5e-3) / 0.05 = 1.008.
  EXPECT_NEAR(p.volts_per_radps(), 1.008, 1e-12);
  const ContinuousMotorModel c = continuous_model(p);
  EXPECT_NEAR((-c.C * c.A.inverse() * c.B)(0, 0), 1.0, 1e-12);
  const MotorModelParams d = discretise_zoh(c, 0.01);
  EXPECT_NEAR(d.dc_gain(), 1.0, 1e-9);
  // A step of 1 rad/s settles at 1 rad/s; a step of 100 rad/s is clamped at 12 V / 1.008.
  MotorModelParams limited = d;
  limited.input_limit = p.voltage_limit_V / p.volts_per_radps();
  MotorModel motor(limited);
  for (int k = 0; k < 500; ++k) motor.advance(100.0);
  EXPECT_NEAR(motor.state_output(), 12.0 / 1.008, 1e-6);
}

TEST(MotorForms, ContinuousEquivalentUndoesTheZeroOrderHold) {
  const ContinuousMotorModel c = continuous_model(SecondOrderMotor{87.7, 0.049, 1.0});
  const ContinuousMotorModel back = continuous_equivalent(discretise_zoh(c, 0.01));
  EXPECT_LT((back.A - c.A).norm(), 1e-8 * c.A.norm());
  EXPECT_LT((back.B - c.B).norm(), 1e-8 * c.B.norm());
}

}  // namespace
}  // namespace trackbench
