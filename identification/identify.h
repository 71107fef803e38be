// Identification of one motor model from logged input and output (issue 10).
//
// The model class is the discrete transfer function of order n with an input delay of d ticks,
//     y(k) = -a1 y(k-1) - ... - an y(k-n) + b1 u(k-1-d) + ... + bn u(k-n-d) + e(k),
// strictly proper like the paper's model (y = C x, D = 0). Two stages:
//   1. least squares on the equation error (ARX): linear, unique, but biased by output noise
//      because y(k-i) enters the regressors;
//   2. output error: the simulated output yhat (driven by u alone) is fitted to y by
//      Levenberg-Marquardt on sum (y - yhat)^2, starting from stage 1; unbiased under white output
//      noise. The gradient is exact: dyhat/db_i = u(k-i-d) / A(q), dyhat/da_i = -yhat(k-i) / A(q).
// Several channels (both wheels) can share one model: their residuals are stacked.
//
// The state-space model is then written in the paper's basis, the only one that makes G and H
// unique for a given transfer function: x1 = the wheel speed (C = [1 0 ...]) and x_{i+1} = the
// time derivative of x_i minus its direct input, i.e. x = O x_any with O = [C; C A; ...; C A^{n-1}]
// the observability matrix of the continuous equivalent A = logm(G) / Ts. For the paper's motor
// (no zero) x2 is exactly dy/dt, and the paper's printed G, H are in this basis to 1e-4
// (docs/identification.md). When G has no real logarithm the discrete observability basis
// [y(k), y(k+1) - ..., ...] is used instead and `basis` says so.
#pragma once

#include <string>
#include <vector>

#include "core/motor_model.h"

namespace trackbench::ident {

// One input/output record (one wheel), sampled every Ts.
struct Channel {
  std::string name;       // "left", "right" ...
  std::vector<double> u;  // motor input
  std::vector<double> y;  // measured wheel speed
};

struct IdentifyOptions {
  // free: the transfer function above, 2n parameters. second_order (order 2 only): the paper's
  // structure, a continuous second-order speed response without a zero,
  // dc_gain wn^2 / (s^2 + 2 zeta wn s + wn^2), held at Ts: 3 parameters (wn, zeta, dc_gain), the
  // discrete zero fixed by the hold. A DC motor's voltage-to-speed response has no zero, and
  // the constraint removes the variance of the fourth parameter (H1 from a step train).
  enum class Structure { kFree, kSecondOrder };
  Structure structure = Structure::kFree;
  int order = 2;                     // n, 1 to 3
  int delay = -1;                    // d >= 0 ticks, or -1: the d in 0..5 with the least ARX residual
  double estimation_fraction = 0.5;  // the first part of every channel estimates, the rest validates
  double Ts_s = 0.01;
  int max_iterations = 200;  // Levenberg-Marquardt
};

// A(q) = 1 + a1 q^-1 + ... + an q^-n, B(q) = b1 q^-1 + ... + bn q^-n, delay d.
struct TransferModel {
  int order = 0;
  int delay = 0;
  std::vector<double> a, b;
};

struct ChannelResult {
  std::string name;
  std::size_t estimation_samples = 0, validation_samples = 0;
  double fit_estimation_pct = 0.0;  // 100 (1 - |y - yhat| / |y - mean y|), simulation from rest
  double fit_validation_pct = 0.0;
  std::vector<double> y_simulated;  // the whole record, simulated from the input alone
};

struct Identified {
  TransferModel arx;              // stage 1
  TransferModel oe;               // stage 2 (the result; with Structure::kSecondOrder the free fit it starts from)
  SecondOrderMotor second_order;  // Structure::kSecondOrder: the fitted wn, zeta, dc_gain
  int iterations = 0;
  bool converged = false;
  double cost_arx = 0.0, cost_oe = 0.0;  // sum of squared output errors on the estimation data
  MotorModelParams model;                // in the paper's basis (see above), D = 0
  std::string basis;
  MotorResponseSummary summary;
  std::vector<ChannelResult> channels;
};

// Refuses (std::invalid_argument, one line naming the channel) an order outside 1..3, a record
// too short for the order (each part needs at least 20 samples per parameter), a constant or
// not persistently exciting input, and outputs that do not move.
Identified identify(const std::vector<Channel>& channels, const IdentifyOptions& options);

// The output of `m` driven by u from rest (y = 0 and u = 0 before k = 0).
std::vector<double> simulate(const TransferModel& m, const std::vector<double>& u);

// 100 (1 - |y - yhat| / |y - mean y|) over [from, to).
double fit_percent(const std::vector<double>& y, const std::vector<double>& yhat, std::size_t from, std::size_t to);

// The state-space model of `m` in the paper's basis (see above); `basis` says which was used.
// The delay is not part of it (a delay of d ticks would add d states); the caller reports it.
MotorModelParams state_space_of(const TransferModel& m, double Ts_s, std::string* basis);

// Step response of a model from rest, `samples` long.
std::vector<double> step_response(const MotorModelParams& m, std::size_t samples);

}  // namespace trackbench::ident
