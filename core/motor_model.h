// The identified DC-motor model of the paper (section V): one discrete single-input,
// single-output state-space model per wheel,
//     x(k+1) = G x(k) + H u(k),   y(k) = C x(k) + D u(k),   sample time Ts.
// u is the motor input (a normalised voltage expressed in rad/s of commanded wheel speed) and
// y the wheel speed in rad/s.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <memory>
#include <utility>
#include <string>
#include <vector>

#include "core/params.h"

namespace trackbench {

// The largest state order a motor model may have (docs/outputs.md, Limits). A DC motor is
// order 1 or 2 (the paper's is 2); every tick costs n^2 per wheel and the checks at load
// (eigenvalues, LQR) n^3, so a 1500 x 1500 G ran for minutes.
inline constexpr int kMaxMotorOrder = 8;

struct MotorModelParams {
  Eigen::MatrixXd G;  // n x n
  Eigen::MatrixXd H;  // n x 1
  Eigen::MatrixXd C;  // 1 x n
  Eigen::MatrixXd D;  // 1 x 1
  double Ts_s = 0.01;
  // |u| is clamped to this inside the motor (a supply limit, e.g. a dc_motor file's voltage
  // limit); +inf, the default, leaves u untouched bit for bit.
  double input_limit = std::numeric_limits<double>::infinity();

  // Empty string if the dimensions fit together, the order is at most kMaxMotorOrder and every
  // entry is finite, otherwise the name of the offending matrix and why ("H: expected 2 x 1, got
  // 3 x 1").
  std::string check() const;
  int order() const { return static_cast<int>(G.rows()); }
  // Steady-state output for a unit constant input: C (I - G)^-1 H + D.
  double dc_gain() const;
};

// The paper's identified model (section V) with C = [1 0], D = 0, Ts = 10 ms: the numbers of
// models/motor_paper.yaml, for code that runs without files (tests, the board emulator). A test
// checks that the two agree.
MotorModelParams paper_motor_model();

// The same motor with its DC gain scaled by `gain_scale` (H and D scaled, so C (I - G)^-1 H + D
// scales exactly) and its dynamics `bandwidth_scale` times faster at the same damping and DC gain:
// the continuous equivalent A = logm(G) / Ts, B = A (G - I)^-1 H (zero-order hold) becomes
// (s A, s B), every eigenvalue scaled by s (natural frequency s wn, zeta unchanged, DC gain
// -C A^-1 B + D unchanged), and is re-discretised with the zero-order hold:
// expm([s A, s B; 0, 0] Ts) = [G', H'; 0, 1]. A scale of exactly 1 returns the matrices as they
// are, bit for bit. Throws std::invalid_argument when G has no real logarithm (an eigenvalue on
// the negative real axis or zero: no continuous model behind it), when G - I is singular
// (an integrator), or for a scale that is not finite and > 0.
MotorModelParams scaled_motor_model(const MotorModelParams& nominal, double gain_scale, double bandwidth_scale);

// ---- Other forms of the motor model (issue 10) ---------------------------------------------------
// Every form ends as a MotorModelParams at the control period. The input u keeps the paper's
// meaning in every form: a normalised voltage expressed in rad/s of commanded wheel speed, so a
// model with unit DC gain settles at the wheel speed it is commanded (see DcMotorParams for how a
// physical motor's volts map onto it). State 1 is the wheel speed, C = [1 0 ...], wherever the
// form lets us choose.

// x' = A x + B u, y = C x + D u (continuous time, u and y as above).
struct ContinuousMotorModel {
  Eigen::MatrixXd A;  // n x n [1/s]
  Eigen::MatrixXd B;  // n x 1
  Eigen::MatrixXd C;  // 1 x n
  Eigen::MatrixXd D;  // 1 x 1
  std::string check() const;  // as MotorModelParams::check, for A, B, C, D
};

// Zero-order hold at Ts: expm([A B; 0 0] Ts) = [G H; 0 1] (Van Loan's augmented exponential), C
// and D unchanged. Throws std::invalid_argument for a malformed model or Ts not finite and > 0.
MotorModelParams discretise_zoh(const ContinuousMotorModel& c, double Ts_s);

// The continuous model whose zero-order hold at d.Ts_s is d: A = logm(G) / Ts,
// B = A (G - I)^-1 H. Well defined only when G has no eigenvalue on the closed negative real
// axis (no real logarithm: a sampled continuous system never has one, so the model is not the
// sample of any) and G - I is invertible (no integrator; then B needs a series instead). Throws
// std::invalid_argument naming the eigenvalue otherwise.
ContinuousMotorModel continuous_equivalent(const MotorModelParams& d);

// The same motor sampled at Ts_s: discretise_zoh(continuous_equivalent(d), Ts_s). Returns d bit
// for bit when Ts_s equals d.Ts_s (to 1e-12 relative), so the paper's model at 10 ms is untouched.
MotorModelParams resample_motor_model(const MotorModelParams& d, double Ts_s);

// A second-order speed response  y/u = dc_gain wn^2 / (s^2 + 2 zeta wn s + wn^2)  in the paper's
// basis: x1 = wheel speed, x2 = its time derivative, A = [0 1; -wn^2 -2 zeta wn],
// B = [0; dc_gain wn^2], C = [1 0], D = 0. wn = 87.7 rad/s, zeta = 0.049, dc_gain = 1 at 10 ms
// gives the paper's G and H (paper-notes).
struct SecondOrderMotor {
  double wn_radps = 87.7;
  double zeta = 0.049;
  double dc_gain = 1.0;
};
ContinuousMotorModel continuous_model(const SecondOrderMotor& m);

// A permanent-magnet DC motor behind a gearbox driving the wheel:
//   L di/dt = V - R i - Ke w_m,   J dw_m/dt = Kt i - b w_m,   wheel speed w = w_m / N,
// with J and b the totals seen at the motor shaft (rotor plus the reflected wheel and gearbox).
// The input is the paper's normalised voltage: u [rad/s] = V / V_per_radps, where
// V_per_radps = N (R b + Kt Ke) / Kt is the voltage that holds the unloaded wheel at 1 rad/s in
// steady state. So the model has unit DC gain, exactly like the paper's, and u is "the commanded
// wheel speed"; the supply limit |V| <= voltage_limit_V is |u| <= voltage_limit_V / V_per_radps.
// States: x1 = wheel speed [rad/s], x2 = armature current [A]; C = [1 0].
struct DcMotorParams {
  double R_ohm = 2.0;             // armature resistance
  double L_H = 0.5e-3;            // armature inductance
  double Kt_Nm_per_A = 0.05;      // torque constant
  double Ke_V_s_per_rad = 0.05;   // back-EMF constant (equal to Kt in SI for an ideal motor)
  double J_kg_m2 = 2e-5;          // inertia at the motor shaft
  double b_N_m_s = 1e-5;          // viscous friction at the motor shaft
  double gear_ratio = 20.0;       // N = motor speed / wheel speed
  double voltage_limit_V = 12.0;  // supply
  double volts_per_radps() const { return gear_ratio * (R_ohm * b_N_m_s + Kt_Nm_per_A * Ke_V_s_per_rad) / Kt_Nm_per_A; }
};
ContinuousMotorModel continuous_model(const DcMotorParams& m);

// Natural frequency, damping and DC gain of a model (its continuous equivalent); wn and zeta of
// the slowest complex pair, or of the slowest real pole (zeta = 1 for a first order) if none.
struct MotorResponseSummary {
  double wn_radps = 0.0;
  double zeta = 0.0;
  double dc_gain = 0.0;
  Eigen::VectorXcd poles_z;  // eigenvalues of G
  Eigen::VectorXcd poles_s;  // log(z) / Ts [1/s]
};
MotorResponseSummary summarise(const MotorModelParams& d);

// The forms a motor model file can take (`form:` in the file, default discrete).
enum class MotorForm { kDiscrete, kContinuous, kSecondOrder, kDcMotor };
const std::vector<std::string>& motor_form_names();  // "discrete", "continuous", "second_order", "dc_motor"
// The keys of a model file of each form (besides `form`), for the loader and the docs.
const std::vector<ParamSpec>& motor_form_specs(MotorForm form);
// What a model file describes, before it meets a control period.
struct MotorModelDescription {
  MotorForm form = MotorForm::kDiscrete;
  MotorModelParams discrete;       // kDiscrete
  ContinuousMotorModel continuous; // kContinuous, and the others once converted
  SecondOrderMotor second_order;   // kSecondOrder
  DcMotorParams dc_motor;          // kDcMotor
  // The input limit the form implies (dc_motor: its supply voltage), +inf otherwise.
  double input_limit = std::numeric_limits<double>::infinity();
};
// Builds a description from a validated key set of motor_form_specs(form). Throws
// std::invalid_argument naming the key ("A: expected 2 x 2 ...").
MotorModelDescription describe_motor(MotorForm form, const ParamSet& keys);
// The model at the control period: a discrete model resampled when its Ts differs, any other
// form discretised with the zero-order hold. Throws std::invalid_argument with the reason.
MotorModelParams motor_model_at(const MotorModelDescription& m, double period_s);

// The state of one motor; the model parameters are shared and immutable.
class MotorModel {
 public:
  explicit MotorModel(const MotorModelParams& params);

  void reset() { x_.setZero(); }
  // Output for input u at the current sample: y(k) = C x(k) + D u.
  double output(double u) const;
  // Advances one sample: x(k+1) = G x(k) + H u(k).
  void advance(double u);
  // Advances one sample over which the input changes (control.compute_delay: a command computed
  // late takes effect part-way through the period): u = pieces[i].second for pieces[i].first
  // seconds, in order, the durations summing to Ts. Each piece is the zero-order hold of the
  // continuous equivalent (continuous_equivalent) over its duration,
  //     x <- Phi(s) x + Gamma(s) u,   expm([A B; 0 0] s) = [Phi Gamma; 0 1],
  // so the pieces' product is the model's own sample when the input does not change (to
  // rounding; advance(u) is what a whole period uses). Throws std::invalid_argument when the
  // model has no continuous equivalent (the scenario loader refuses such a model first).
  void advance_pieces(const std::vector<std::pair<double, double>>& pieces);
  // Output of the state alone, C x(k) (what the wheel speed is before the next input).
  double state_output() const;
  const Eigen::VectorXd& state() const { return x_; }
  const MotorModelParams& params() const { return params_; }

 private:
  MotorModelParams params_;
  Eigen::VectorXd x_;
  // advance_pieces' zero-order holds by duration, computed when first needed (a fixed delay
  // uses two durations; a measured one new ones every tick, so the cache is kept small).
  struct Hold {
    double duration_s;
    Eigen::MatrixXd phi, gamma;
  };
  std::vector<Hold> holds_;
  std::shared_ptr<const ContinuousMotorModel> continuous_;
};

}  // namespace trackbench
