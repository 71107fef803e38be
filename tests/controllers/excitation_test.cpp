// The excitation signals of controllers/excitation.h (issue 10).
#include <gtest/gtest.h>

#include <cmath>

#include "controllers/excitation.h"

namespace trackbench {
namespace {

ExcitationParams prbs(double band_hz, std::uint64_t seed) {
  ExcitationParams p;
  p.signal = ExcitationParams::Signal::kPrbs;
  p.band_hz = band_hz;
  p.seed = seed;
  p.amplitude = {5.0, 3.0};
  p.offset = {1.0, -2.0};
  return p;
}

TEST(Excitation, PrbsIsPlusMinusAmplitudeAboutTheOffsetAndRepeatsForTheSameSeed) {
  ExcitationSignal a(prbs(50.0, 4), 0.01), b(prbs(50.0, 4), 0.01), c(prbs(50.0, 5), 0.01);
  int differ = 0;
  for (std::int64_t k = 0; k < 2000; ++k) {
    const WheelSpeeds x = a.at_tick(k), y = b.at_tick(k), z = c.at_tick(k);
    EXPECT_TRUE(x.left == 6.0 || x.left == -4.0) << x.left;
    EXPECT_TRUE(x.right == 1.0 || x.right == -5.0) << x.right;
    EXPECT_EQ(x.left, y.left);
    EXPECT_EQ(x.right, y.right);
    differ += x.left != z.left;
  }
  EXPECT_GT(differ, 500);  // another seed, another sequence (about half the samples differ)
}

TEST(Excitation, PrbsSwitchesOnlyOnTheClockItsBandGives) {
  // band 10 Hz at 10 ms: -3 dB of sinc^2 at 0.443 / Tc, so Tc = round(0.443 / 0.1) = 4 ticks.
  ExcitationSignal s(prbs(10.0, 1), 0.01);
  EXPECT_EQ(s.prbs_clock_ticks(), 4);
  double previous = s.at_tick(0).left;
  for (std::int64_t k = 1; k < 400; ++k) {
    const double v = s.at_tick(k).left;
    if (k % 4 != 0) {
      EXPECT_EQ(v, previous) << "k = " << k;
    }
    previous = v;
  }
}

TEST(Excitation, PrbsIsBalancedWhiteAndUncorrelatedBetweenTheWheels) {
  // A maximum-length sequence: mean ~ 0 and autocorrelation ~ 0 off lag 0. Over 20000 samples the
  // standard error of each estimate is 1 / sqrt(20000) = 0.007; 0.03 is four of them.
  ExcitationParams p = prbs(50.0, 9);
  p.offset = {0.0, 0.0};
  p.amplitude = {1.0, 1.0};
  ExcitationSignal s(p, 0.01);
  const int n = 20000;
  std::vector<double> l(n), r(n);
  for (int k = 0; k < n; ++k) {
    const WheelSpeeds w = s.at_tick(k);
    l[static_cast<size_t>(k)] = w.left;
    r[static_cast<size_t>(k)] = w.right;
  }
  double mean = 0.0, cross = 0.0;
  for (int k = 0; k < n; ++k) {
    mean += l[static_cast<size_t>(k)] / n;
    cross += l[static_cast<size_t>(k)] * r[static_cast<size_t>(k)] / n;
  }
  EXPECT_LT(std::abs(mean), 0.03);
  EXPECT_LT(std::abs(cross), 0.03);
  for (int lag = 1; lag <= 10; ++lag) {
    double acf = 0.0;
    for (int k = lag; k < n; ++k) acf += l[static_cast<size_t>(k)] * l[static_cast<size_t>(k - lag)] / (n - lag);
    EXPECT_LT(std::abs(acf), 0.03) << "lag " << lag;
  }
}

TEST(Excitation, StepTrainHoldsEachLevelForHoldSAfterTheStartAndZeroBefore) {
  ExcitationParams p;
  p.signal = ExcitationParams::Signal::kStep;
  p.hold_s = 0.5;
  p.start_s = 0.2;
  p.amplitude = {4.0, 4.0};
  p.offset = {1.0, 1.0};
  ExcitationSignal s(p, 0.01);
  for (std::int64_t k = 0; k < 20; ++k) EXPECT_EQ(s.at_tick(k).left, 0.0) << k;
  for (std::int64_t k = 20; k < 70; ++k) EXPECT_EQ(s.at_tick(k).left, 5.0) << k;
  for (std::int64_t k = 70; k < 120; ++k) EXPECT_EQ(s.at_tick(k).left, 1.0) << k;
  EXPECT_EQ(s.at_tick(120).left, 5.0);
}

TEST(Excitation, MultisineStaysWithinTheAmplitudeAndChirpSweepsItsBand) {
  ExcitationParams p;
  p.signal = ExcitationParams::Signal::kMultisine;
  p.amplitude = {2.0, 2.0};
  ExcitationSignal m(p, 0.01);
  double peak = 0.0;
  for (std::int64_t k = 0; k < 4000; ++k) peak = std::max(peak, std::abs(m.at_tick(k).left));
  EXPECT_LE(peak, 2.0);
  EXPECT_GT(peak, 0.5);  // Schroeder phases: a crest factor well below N
  // Chirp 1 -> 3 Hz over 10 s: zero crossings per second go from about 2 to about 6.
  p.signal = ExcitationParams::Signal::kChirp;
  p.f0_hz = 1.0;
  p.f1_hz = 3.0;
  p.sweep_s = 10.0;
  ExcitationSignal c(p, 0.001);
  const auto crossings = [&c](std::int64_t from, std::int64_t to) {
    int n = 0;
    for (std::int64_t k = from + 1; k < to; ++k) n += (c.at_tick(k).left > 0) != (c.at_tick(k - 1).left > 0);
    return n;
  };
  EXPECT_NEAR(crossings(0, 1000), 2.2, 1.0);      // mean frequency over [0, 1] s: 1.1 Hz
  EXPECT_NEAR(crossings(9000, 10000), 5.8, 1.0);  // over [9, 10] s: 2.9 Hz
}

TEST(Excitation, AFrequencyAtOrAboveNyquistIsRefused) {
  const ControllerEntry e = excitation_entry();
  ParamSet p = defaults_of(e.params);
  p.set("frequencies_hz", NumberList{10.0, 60.0});
  p.set("signal", std::string("multisine"));
  EXPECT_THROW(e.create(p, ControllerSetup{{}, 0.01}), std::invalid_argument);
}

}  // namespace
}  // namespace trackbench
