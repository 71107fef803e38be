// mppi: model predictive path integral control with the structure of Nav2's nav2_mppi_controller
// (G. Williams et al., "Aggressive Driving with Model Predictive Path Integral Control", ICRA 2016;
// Nav2's Optimizer: sample, roll out, score, softmax-weighted update, shift). Parameter names are
// Nav2's where Nav2 has the parameter; docs/controllers.md lists Nav2's defaults beside ours.
//
// Each tick, from the robot's pose and a control sequence U = (v_i, omega_i), i < T (time_steps),
// u_i held over [t + i dt, t + (i + 1) dt], dt = model_dt:
//   1. K = batch_size samples: v_ki = v_i + N(0, vx_std^2), omega_ki = omega_i + N(0, wz_std^2),
//      clamped to [vx_min, vx_max] x [-wz_max, wz_max] (Nav2 bounds its noised controls so too) and,
//      with a finite ControllerSetup::max_wheel_speed_radps, scaled into |v| + b |omega| <= r w_max
//      (the wheel clamp's diamond; the update, a convex combination, stays inside it);
//   2. each sample rolled out with the unicycle, Euler steps as Nav2 (the heading before the step):
//      th_{i+1} = th_i + omega_ki dt,  p_{i+1} = p_i + v_ki (cos th_i, sin th_i) dt;
//   3. its cost, against the timed reference r_i at t + i dt (the path of Nav2's critics is here the
//      reference itself, sample i of the rollout scored against the reference at the same time):
//      S_k = sum_i [ position_weight |p_{i+1} - r_{i+1}|^2 + heading_weight (1 - cos(th_{i+1} - th_r,i+1))
//                    + twist_weight ((v_ki - v_r,i)^2 + (omega_ki - omega_r,i)^2) ]
//            + gamma / vx_std^2 sum_i (v_ki - v_i) v_i + gamma / wz_std^2 sum_i (omega_ki - omega_i) omega_i
//      (the last two: Nav2's control cost, the information-theoretic term; skipped for a zero std);
//   4. the update U <- sum_k w_k U_k with w_k = exp(-(S_k - min S) / temperature) / sum_j (...);
//   5. iteration_count times 1-4; the command is u_0; the sequence is then shifted by one control
//      period (period_s / model_dt steps, interpolated; the last control held) for the next tick.
// The first sequence is the reference's twist (Nav2 starts from zeros; a timed reference gives the
// feed-forward). Random numbers: xoshiro256** seeded from ControllerSetup::seed (reseeded by reset),
// Box-Muller normals, so the same scenario and seed give the same run on the same build.
// The K x T arrays are float (as Nav2) and positions are relative to the robot, so their precision
// does not depend on where the robot is; they are allocated once, when the controller is created.
// Not carried over: obstacle and costmap critics, acceleration limits, the Savitzky-Golay smoothing
// of the sequence, the one-period pose prediction, reversing preferences.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <vector>

#include "controllers/controller.h"

namespace trackbench {

struct MppiParams {
  int batch_size = 1000;
  int time_steps = 30;
  double model_dt = 0.05;  // [s]
  int iteration_count = 1;
  double temperature = 0.3;
  double gamma = 0.015;
  double vx_std = 0.1;   // [m/s]   (Nav2: 0.2, for a 0.5 m/s robot; our references run at 0.1-0.2 m/s)
  double wz_std = 0.3;   // [rad/s] (Nav2: 0.4)
  double vx_max = 0.5;   // [m/s]
  double vx_min = -0.35; // [m/s]
  double wz_max = 1.9;   // [rad/s]
  double position_weight = 50.0;  // [1/m^2]
  double heading_weight = 2.0;
  double twist_weight = 1.0;      // [s^2/m^2], [s^2/rad^2]
};

// The one-sample generator (xoshiro256**, seeded through splitmix64).
class MppiRandom {
 public:
  explicit MppiRandom(std::uint64_t seed = 1) { reseed(seed); }
  void reseed(std::uint64_t seed);
  std::uint64_t next();

 private:
  std::uint64_t s_[4];
};

class MppiOptimizer {
 public:
  using Samples = Eigen::Array<float, Eigen::Dynamic, Eigen::Dynamic>;  // K x T
  using Sequence = Eigen::Array<float, 1, Eigen::Dynamic>;              // 1 x T

  MppiOptimizer(const MppiParams& p, const ControllerSetup& setup);
  void reseed(std::uint64_t seed) { rng_.reseed(seed); }
  void set_sequence(const Sequence& v, const Sequence& omega);
  // U(i) <- U(i + steps), linearly interpolated, the last control held.
  void shift(double steps);
  // Steps 1-4 once. `ref` holds T + 1 samples: ref[i] is the reference at t + i model_dt.
  void iterate(const Pose2& robot, const std::vector<ReferenceSample>& ref);

  const Sequence& v() const { return v_; }
  const Sequence& omega() const { return w_; }
  const Samples& sample_v() const { return sv_; }
  const Samples& sample_omega() const { return sw_; }
  // Rollout positions after each step, relative to the robot's position at the last iterate [m].
  const Samples& rollout_x() const { return x_; }
  const Samples& rollout_y() const { return y_; }
  const Eigen::ArrayXf& costs() const { return costs_; }
  const Eigen::ArrayXf& weights() const { return weights_; }

 private:
  MppiParams p_;
  ControllerSetup setup_;
  MppiRandom rng_;
  Sequence v_, w_, shift_buffer_;
  Samples sv_, sw_, th_, c_, s_, x_, y_;
  Eigen::ArrayXf costs_, weights_;
};

class MppiController final : public Controller {
 public:
  MppiController(const MppiParams& p, const ControllerSetup& setup);
  void reset(const Observation& first) override;
  Command step(const Observation& obs) override;
  int preview_samples() const override { return samples_; }
  const MppiOptimizer& optimizer() const { return opt_; }

 private:
  MppiParams p_;
  ControllerSetup setup_;
  MppiOptimizer opt_;
  int samples_;
  bool started_ = false;
  std::vector<ReferenceSample> ref_;
};

// The reference at obs.t + tau for 0 <= tau <= (horizon size) period_s, linear between the samples
// of `horizon` (sample j at obs.t + (j + 1) period_s) and obs.reference at tau = 0.
ReferenceSample mppi_reference_at(const Observation& obs, const std::vector<ReferenceSample>& horizon,
                                  double period_s, double tau);

ControllerEntry mppi_entry();

}  // namespace trackbench
