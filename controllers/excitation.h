// excitation: open-loop wheel commands for motor identification (issue 10). The controller
// ignores the measurement and commands each wheel
//     w_cmd(t) = offset + amplitude s(t - start_s)   for t >= start_s,   0 before,
// where s is one of:
//   step       a square wave 1, 0, 1, 0 ... each level held hold_s (a train of steps up and down);
//   prbs       a maximum-length pseudo-random binary sequence (+-1) from a 31-bit shift register
//              seeded with `seed`, switching every round(0.443 / (band_hz period)) ticks (at least
//              1): its spectrum is flat to within 3 dB up to band_hz (sinc^2 of the hold time);
//   chirp      sin of a linear frequency sweep f0_hz -> f1_hz over sweep_s, repeated;
//   multisine  the sum of N sines at frequencies_hz, each of amplitude 1 / N (so |s| <= 1), with
//              Schroeder's phases phi_k = -pi k (k - 1) / N for a low crest factor.
// Each wheel has its own amplitude and offset; the prbs of the right wheel starts its register
// elsewhere (an independent seed), so the two wheels' inputs are uncorrelated and a per-wheel fit
// is not confused by the other wheel. With inner_loop: none the command is the motor input u.
#pragma once

#include <cstdint>

#include "controllers/controller.h"

namespace trackbench {

struct ExcitationParams {
  enum class Signal { kStep, kPrbs, kChirp, kMultisine };
  Signal signal = Signal::kPrbs;
  WheelSpeeds amplitude{5.0, 5.0};  // [rad/s]
  WheelSpeeds offset{0.0, 0.0};     // [rad/s]
  double start_s = 0.0;
  double hold_s = 1.0;                                                            // step
  double band_hz = 50.0;                                                          // prbs
  std::uint64_t seed = 1;                                                         // prbs
  double f0_hz = 0.1, f1_hz = 20.0, sweep_s = 20.0;                               // chirp
  std::vector<double> frequencies_hz{0.5, 1.0, 2.0, 4.0, 8.0, 12.0, 16.0, 20.0};  // multisine
};

// The signal generator, one per run: value(k) for successive ticks k = 0, 1, 2 ... (the prbs
// register only moves forward; reset() starts it again).
class ExcitationSignal {
 public:
  ExcitationSignal(const ExcitationParams& p, double period_s);
  void reset();
  // The wheel commands at tick k (time k period_s).
  WheelSpeeds at_tick(std::int64_t k);
  // Ticks between prbs switches.
  std::int64_t prbs_clock_ticks() const { return clock_ticks_; }

 private:
  double shape(double tau_s, int wheel);  // s(tau), tau >= 0
  ExcitationParams p_;
  double period_s_;
  std::int64_t clock_ticks_ = 1;
  std::uint32_t lfsr_[2] = {1, 1};
  std::int64_t clock_index_ = -1;
  double level_[2] = {1.0, 1.0};
};

ControllerEntry excitation_entry();

}  // namespace trackbench
