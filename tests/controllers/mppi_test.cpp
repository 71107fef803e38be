// mppi: properties of the update (controllers/mppi.h) - temperature -> 0 picks the best sample, zero
// noise leaves the sequence and its rollout as they are, the temperature spreads the weights, the
// samples keep to their bounds - the shift, the reference interpolation, the seed, then the
// controller in the kinematic closed loop.
#include <gtest/gtest.h>

#include <cmath>

#include "controllers/mppi.h"
#include "core/trajectory.h"
#include "kinematic_sim.h"

namespace trackbench {
namespace {

MppiParams mppi_small() {
  MppiParams p;
  p.batch_size = 200;
  p.time_steps = 10;
  return p;
}

// The reference along +x at 0.2 m/s from (0, 0.1): T + 1 samples at i dt.
std::vector<ReferenceSample> mppi_line_ref(const MppiParams& p) {
  std::vector<ReferenceSample> ref(static_cast<std::size_t>(p.time_steps) + 1);
  for (int i = 0; i <= p.time_steps; ++i) {
    ReferenceSample& r = ref[static_cast<std::size_t>(i)];
    r.t = i * p.model_dt;
    r.pose = {0.2 * r.t, 0.1, 0.0};
    r.twist = {0.2, 0.0};
  }
  return ref;
}

MppiOptimizer::Sequence mppi_constant(int n, float value) { return MppiOptimizer::Sequence::Constant(n, value); }

TEST(Mppi, TemperatureToZeroPicksTheBestSample) {
  MppiParams p = mppi_small();
  p.temperature = 1e-30;  // exp(-(S_k - min S) / T): 1 for the best sample, 0 (underflow) for every other
  MppiOptimizer opt(p, ControllerSetup{});
  opt.set_sequence(mppi_constant(p.time_steps, 0.1f), mppi_constant(p.time_steps, 0.2f));
  opt.iterate({0.0, 0.0, 0.0}, mppi_line_ref(p));
  Eigen::Index best;
  opt.costs().minCoeff(&best);
  EXPECT_EQ(opt.weights()(best), 1.0f);
  for (int i = 0; i < p.time_steps; ++i) {
    EXPECT_EQ(opt.v()(i), opt.sample_v()(best, i)) << i;
    EXPECT_EQ(opt.omega()(i), opt.sample_omega()(best, i)) << i;
  }
}

TEST(Mppi, ZeroNoiseLeavesTheSequenceAndItsRollout) {
  MppiParams p = mppi_small();
  p.vx_std = 0.0;
  p.wz_std = 0.0;
  MppiOptimizer opt(p, ControllerSetup{});
  MppiOptimizer::Sequence v(p.time_steps), w(p.time_steps);
  for (int i = 0; i < p.time_steps; ++i) {
    const float fi = static_cast<float>(i);
    v(i) = 0.1f + 0.01f * fi, w(i) = 0.5f - 0.1f * fi;
  }
  opt.set_sequence(v, w);
  const Pose2 robot{3.0, -2.0, 0.7};
  opt.iterate(robot, mppi_line_ref(p));
  // Every sample is the sequence, so the weights are equal and their average is the sequence (to float
  // rounding of a sum of K = 200 terms: 200 * 2^-24 relative).
  for (int i = 0; i < p.time_steps; ++i) {
    EXPECT_NEAR(opt.v()(i), v(i), 2e-5) << i;
    EXPECT_NEAR(opt.omega()(i), w(i), 2e-5) << i;
  }
  // Each rollout is the Euler integration of the sequence (heading before the step), relative to the robot.
  double th = robot.theta, x = 0.0, y = 0.0;
  for (int i = 0; i < p.time_steps; ++i) {
    x += v(i) * std::cos(th) * p.model_dt;
    y += v(i) * std::sin(th) * p.model_dt;
    th += w(i) * p.model_dt;
    for (int k : {0, 57, p.batch_size - 1}) {
      EXPECT_NEAR(opt.rollout_x()(k, i), x, 1e-6) << i;
      EXPECT_NEAR(opt.rollout_y()(k, i), y, 1e-6) << i;
    }
  }
}

TEST(Mppi, AHigherTemperatureSpreadsTheWeights) {
  // The same seed draws the same samples, so only the temperature changes: the effective number of
  // samples 1 / sum w^2 grows with it, from 1 towards K.
  const ControllerSetup setup;
  double last = 0.0;
  for (double temperature : {1e-3, 1e-2, 1e-1, 1.0, 10.0, 1e4}) {
    MppiParams p = mppi_small();
    p.temperature = temperature;
    MppiOptimizer opt(p, setup);
    opt.set_sequence(mppi_constant(p.time_steps, 0.1f), mppi_constant(p.time_steps, 0.2f));
    opt.iterate({0.0, 0.0, 0.0}, mppi_line_ref(p));
    EXPECT_NEAR(opt.weights().sum(), 1.0, 1e-5);
    const double ess = 1.0 / opt.weights().square().sum();
    EXPECT_GT(ess, last) << temperature;
    last = ess;
  }
  EXPECT_GT(last, 0.99 * 200);  // T = 1e4: cost differences of O(1) leave the weights uniform
}

TEST(Mppi, SamplesKeepToTheBoxAndTheWheelDiamond) {
  MppiParams p = mppi_small();
  p.vx_std = 1.0;  // wide noise, so that the limits bind
  p.wz_std = 3.0;
  ControllerSetup setup;  // r = 0.06, b = 0.275
  setup.max_wheel_speed_radps = 3.0;  // r w_max = 0.18 m/s
  MppiOptimizer opt(p, setup);
  opt.set_sequence(mppi_constant(p.time_steps, 0.1f), mppi_constant(p.time_steps, 0.0f));
  opt.iterate({0.0, 0.0, 0.0}, mppi_line_ref(p));
  const auto& sv = opt.sample_v();
  const auto& sw = opt.sample_omega();
  EXPECT_GE(sv.minCoeff(), p.vx_min - 1e-6);
  EXPECT_LE(sv.maxCoeff(), p.vx_max + 1e-6);
  EXPECT_LE(sw.abs().maxCoeff(), p.wz_max + 1e-6);
  EXPECT_LE((sv.abs() + 0.275f * sw.abs()).maxCoeff(), 0.18f * (1.0f + 1e-6f));
  // The update is a convex combination, inside the diamond too.
  EXPECT_LE((opt.v().abs() + 0.275f * opt.omega().abs()).maxCoeff(), 0.18f * (1.0f + 1e-6f));
}

TEST(Mppi, ShiftMovesTheSequenceByAFractionOfAStep) {
  MppiParams p = mppi_small();
  MppiOptimizer opt(p, ControllerSetup{});
  MppiOptimizer::Sequence v(p.time_steps);
  for (int i = 0; i < p.time_steps; ++i) v(i) = static_cast<float>(i);
  opt.set_sequence(v, v);
  opt.shift(0.2);  // a 10 ms period on 50 ms steps
  for (int i = 0; i + 1 < p.time_steps; ++i) EXPECT_NEAR(opt.v()(i), i + 0.2, 1e-6) << i;
  EXPECT_EQ(opt.v()(p.time_steps - 1), p.time_steps - 1);  // the last control held
  opt.shift(1.0);
  EXPECT_NEAR(opt.omega()(0), 1.2, 1e-6);
}

TEST(Mppi, ReferenceIsInterpolatedBetweenHorizonSamples) {
  const auto line = make_line(LineParams{});  // 0.1 m/s along +x
  Observation obs;
  obs.t = 1.0;
  obs.reference = line->sample(1.0);
  std::vector<ReferenceSample> horizon;
  for (int i = 0; i < 10; ++i) horizon.push_back(line->sample(1.0 + (i + 1) * 0.01));
  EXPECT_EQ(mppi_reference_at(obs, horizon, 0.01, 0.0).pose.x, obs.reference.pose.x);
  EXPECT_NEAR(mppi_reference_at(obs, horizon, 0.01, 0.05).pose.x, horizon[4].pose.x, 1e-15);
  EXPECT_NEAR(mppi_reference_at(obs, horizon, 0.01, 0.015).pose.x, 0.1 * 1.015, 1e-12);
  EXPECT_NEAR(mppi_reference_at(obs, horizon, 0.01, 0.005).pose.x, 0.1 * 1.005, 1e-12);
}

TEST(Mppi, TheSeedFixesTheRun) {
  LineParams lp;
  lp.speed_mps = 0.2;
  const auto line = make_line(lp);
  const auto run = [&](std::uint64_t seed) {
    MppiParams p = mppi_small();
    ControllerSetup setup;
    setup.seed = seed;
    MppiController c(p, setup);
    std::vector<double> out;
    Observation obs;
    obs.pose = {0.0, 0.2, 0.0};
    for (int k = 0; k < 20; ++k) {
      obs.t = 0.01 * k;
      obs.reference = line->sample(obs.t);
      obs.horizon.clear();
      for (int i = 0; i < c.preview_samples(); ++i) obs.horizon.push_back(line->sample(obs.t + (i + 1) * 0.01));
      if (k == 0) c.reset(obs);
      const Command cmd = c.step(obs);
      out.push_back(cmd.twist.v);
      out.push_back(cmd.twist.omega);
    }
    return out;
  };
  EXPECT_EQ(run(7), run(7));
  EXPECT_NE(run(7), run(8));
}

TEST(Mppi, TracksTheFigureEightAndTheLine) {
  // The bounds of the feed-forward controllers in tracking_test.cpp: within 2 cm after the first lap
  // of the figure eight, within 5 mm of the line at the end, never far beyond the start offset.
  FigureEightParams f;
  f.period_s = 60.0;
  const auto eight = make_figure_eight(f);
  Pose2 start = eight->sample(0.0).pose;
  start.y -= 0.1;
  auto c = testing::make_default_controller("mppi");
  testing::KinematicSimConfig cfg;
  cfg.start = start;
  cfg.duration_s = 90.0;
  const testing::KinematicRun r = testing::run_kinematic(*c, *eight, cfg);
  EXPECT_LT(r.max_error_after_half_m, 0.02);
  EXPECT_LT(r.max_error_norm_m, 0.11);

  LineParams lp;
  lp.speed_mps = 0.1;
  const auto line = make_line(lp);
  auto c2 = testing::make_default_controller("mppi");
  cfg.start = {0.0, 0.2, 0.0};
  cfg.duration_s = 40.0;
  const testing::KinematicRun l = testing::run_kinematic(*c2, *line, cfg);
  EXPECT_LT(l.final_error_m, 0.005);
  EXPECT_LT(l.max_error_norm_m, 0.2 + 0.01);
}

}  // namespace
}  // namespace trackbench
