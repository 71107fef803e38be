#include <gtest/gtest.h>

#include <cmath>

#include "core/motor_model.h"

namespace trackbench {
namespace {

// The paper's G and H (section V) with C = [1 0]: state 1 is the wheel speed (paper-notes).
MotorModelParams paper_motor() { return paper_motor_model(); }

TEST(MotorModel, StepResponseEqualsTheScalarRecursionFor200Steps) {
  MotorModel motor(paper_motor());
  // The recursion written out by hand in scalars, independent of Eigen.
  double x1 = 0.0, x2 = 0.0;
  for (int k = 0; k < 200; ++k) {
    const double u = 1.0;
    EXPECT_NEAR(motor.output(u), x1, 1e-12) << "k = " << k;
    motor.advance(u);
    const double n1 = 0.6494 * x1 + 0.0084 * x2 + 0.3506 * u;
    const double n2 = -64.6204 * x1 + 0.5769 * x2 + 64.6204 * u;
    x1 = n1;
    x2 = n2;
  }
}

TEST(MotorModel, SpeedStateHasUnitDcGain) {
  // (I - G)^-1 H = [1, 0]': the first state settles at the input (paper-notes).
  EXPECT_NEAR(paper_motor().dc_gain(), 1.0, 1e-3);
  MotorModel motor(paper_motor());
  for (int k = 0; k < 1000; ++k) motor.advance(2.5);
  EXPECT_NEAR(motor.state_output(), 2.5, 2.5e-3);
}

TEST(MotorModel, PrintedOutputMatrixHasZeroDcGain) {
  // With the paper's printed C = [0 1] the output returns to zero: why we read C = [1 0].
  MotorModelParams p = paper_motor();
  p.C << 0.0, 1.0;
  EXPECT_NEAR(p.dc_gain(), 0.0, 1e-2);
}

TEST(MotorModel, StepOvershootsAbout80PercentAt40ms) {
  // ZOH discretisation of wn = 87.7 rad/s, zeta = 0.049 (paper-notes): peak ~1.8 after ~4 samples.
  MotorModel motor(paper_motor());
  double peak = 0.0;
  int peak_k = 0;
  for (int k = 1; k <= 50; ++k) {
    motor.advance(1.0);
    if (motor.state_output() > peak) {
      peak = motor.state_output();
      peak_k = k;
    }
  }
  EXPECT_NEAR(peak, 1.8, 0.05);
  EXPECT_EQ(peak_k, 4);
}

TEST(MotorModel, CheckNamesTheMatrixWithTheWrongShape) {
  MotorModelParams p = paper_motor();
  p.H.resize(3, 1);
  p.H.setZero();
  EXPECT_EQ(p.check(), "H: expected 2 x 1, got 3 x 1");
  p = paper_motor();
  p.G(0, 1) = std::nan("");
  EXPECT_EQ(p.check(), "G: entries must be finite");
  EXPECT_EQ(paper_motor().check(), "");
}

}  // namespace
}  // namespace trackbench
