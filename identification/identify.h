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
  int order = 2;                     // n, 1 to 3, or -1: chosen with the delay (below)
  int delay = -1;                    // d >= 0 ticks, or -1: chosen with the order (below)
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

// One (order, delay) pair that the search considered. Order and delay are chosen together on the
// validation data by the criterion
//     J = N_v ln(V_v / N_v) + k ln(N_v),
// V_v the squared output error (the model simulated from the input alone) summed over the
// validation part of every channel, N_v its samples, k = 2 n the free parameters: BIC's parsimony
// penalty applied to held-out error. V_v is floored at N_v (1e-6 rms(y))^2, so that noise-free
// candidates that all fit to round-off tie and the one with fewer parameters wins. The least J
// wins; a tie goes to fewer parameters, then to the shorter delay.
struct Candidate {
  enum class Status {
    kFitted,
    kRankDeficient,  // the least-squares regressors are collinear: over-parameterised for the data
    kTooShort,       // the record is too short for this order
  };
  int order = 0, delay = 0;
  Status status = Status::kFitted;
  long rank = 0;                    // of the least-squares regressors (2 n when full)
  double validation_cost = 0.0;     // V_v
  double criterion = 0.0;           // J (kFitted only)
  double fit_validation_pct = 0.0;  // over all channels' validation parts together
};

// What the data does not support in the chosen model: each a sentence for the user.
struct Doubt {
  enum class Kind {
    kPoleAtZero,          // |z| <= kPoleAtZero: no continuous-time equivalent; a delay or a dead-beat mode
    kFastPole,            // |z| < kFastPole: faster than Ts / 3, hardly seen by the data
    kNegativeRealPole,    // z on the negative real axis: no continuous-time equivalent
    kCancelledPole,       // the pole's mode carries less than kMinModeShare of the impulse response
    kUndetermined,        // a parameter whose standard error exceeds half its size
    kSearchPrefersOther,  // a given order or delay: another pair of the full search scores better
  };
  Kind kind;
  std::string text;
};
constexpr double kPoleAtZero = 1e-6;
constexpr double kFastPole = 0.05;      // e^-3: a mode settled to 5 % within one tick
constexpr double kMinModeShare = 0.05;  // a mode carrying less is a near pole-zero cancellation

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
  // How the order and delay were chosen (every pair considered, in order then delay), and why.
  std::vector<Candidate> candidates;
  bool order_searched = false, delay_searched = false;
  // The fitted parameters' standard errors, from the least-squares covariance at the optimum,
  // sigma^2 (J'J)^-1 with sigma^2 = cost / (N_e - k): per name ("a1" ... "bn", or "wn_radps",
  // "zeta", "dc_gain" for the second-order structure), value, standard error.
  struct Parameter {
    std::string name;
    double value = 0.0, standard_error = 0.0;
    bool determined = true;  // standard error at most half the value's size
  };
  std::vector<Parameter> parameters;
  // The share of the impulse response (its l1 norm) that each pole's mode carries, in the order of
  // summary.poles_z.
  std::vector<double> mode_share;
  std::vector<Doubt> doubts;
};

// Refuses (std::invalid_argument, one line naming the channel) an order outside 1..3 (or -1), a record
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

// The fitted dynamics in words that rebuild exactly that model (to the 6 significant digits
// printed): from the continuous equivalent (when G has a real logarithm) real poles as time
// constants, complex pairs as wn and zeta (never a real pole as "zeta 1"), the zeros in s and the
// DC gain; otherwise the poles and zeros in z with the DC gain. E.g.
//   "poles tau 0.0414306 s, tau 0.0131149 s; zeros (s) none; DC gain 1"
//   "poles wn 87.7016 rad/s zeta 0.0479445; zeros (s) -35267; DC gain 0.986987"
//   "poles (z) 0, 0.5; zeros (z) -0.5; DC gain 3 (discrete only: no continuous-time equivalent)"
std::string dynamics_text(const MotorModelParams& m);

}  // namespace trackbench::ident
