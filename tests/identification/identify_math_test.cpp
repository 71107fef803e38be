// The identification maths without files: exact data gives the exact model back, and the
// paper's basis is the one its printed G, H are in.
#include <gtest/gtest.h>

#include "controllers/excitation.h"
#include "identification/identify.h"

namespace trackbench::ident {
namespace {

Channel simulated(const MotorModelParams& m, ExcitationParams::Signal signal, double seconds, int delay = 0) {
  ExcitationParams p;
  p.signal = signal;
  ExcitationSignal s(p, m.Ts_s);
  MotorModel motor(m);
  Channel c{"left", {}, {}};
  std::vector<double> inputs;
  const auto n = static_cast<std::int64_t>(std::llround(seconds / m.Ts_s));
  for (std::int64_t k = 0; k < n; ++k) inputs.push_back(s.at_tick(k).left);
  for (std::int64_t k = 0; k < n; ++k) {
    c.u.push_back(inputs[static_cast<size_t>(k)]);
    c.y.push_back(motor.state_output());
    motor.advance(k - delay >= 0 ? inputs[static_cast<size_t>(k - delay)] : 0.0);
  }
  return c;
}

TEST(IdentifyMath, NoiseFreePrbsGivesThePaperModelToRoundOff) {
  const MotorModelParams paper = paper_motor_model();
  IdentifyOptions o;
  const Identified r = identify({simulated(paper, ExcitationParams::Signal::kPrbs, 4.0)}, o);
  EXPECT_EQ(r.oe.delay, 0);
  // The paper's printed G is in the continuous basis (x2 = dx1/dt) only to about 1e-4 (rounding
  // to four decimals); identification returns the transfer function exactly, in that basis.
  EXPECT_LT((r.model.G - paper.G).cwiseAbs().maxCoeff(), 1e-2);
  EXPECT_LT(((r.model.G - paper.G).array() / paper.G.array()).abs().maxCoeff(), 2e-4);
  EXPECT_LT(((r.model.H - paper.H).array() / paper.H.array()).abs().maxCoeff(), 2e-4);
  // Transfer-function invariants are exact: poles and DC gain to round-off.
  EXPECT_NEAR(r.summary.dc_gain, paper.dc_gain(), 1e-9);
  EXPECT_GT(r.channels[0].fit_validation_pct, 99.9999);
}

TEST(IdentifyMath, DelayIsFoundAndLeftOutOfTheModel) {
  const MotorModelParams paper = paper_motor_model();
  const Identified r = identify({simulated(paper, ExcitationParams::Signal::kPrbs, 4.0, 1)}, IdentifyOptions{});
  EXPECT_EQ(r.oe.delay, 1);
  EXPECT_LT(((r.model.H - paper.H).array() / paper.H.array()).abs().maxCoeff(), 2e-4);
}

TEST(IdentifyMath, OrderOutsideOneToThreeIsRefused) {
  IdentifyOptions o;
  o.order = 4;
  EXPECT_THROW(identify({simulated(paper_motor_model(), ExcitationParams::Signal::kPrbs, 4.0)}, o),
               std::invalid_argument);
}

}  // namespace
}  // namespace trackbench::ident
