#include "core/motor_model.h"

#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>

namespace trackbench {

namespace {
std::string shape(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + " x " + std::to_string(m.cols());
}
}  // namespace

std::string MotorModelParams::check() const {
  const auto n = G.rows();
  if (n < 1 || G.cols() != n) return "G: expected a square matrix, got " + shape(G);
  if (n > kMaxMotorOrder)
    return "G: a model of order " + std::to_string(n) + " (G is " + shape(G) + "); at most " +
           std::to_string(kMaxMotorOrder) + " states (a DC motor has 1 or 2)";
  if (H.rows() != n || H.cols() != 1)
    return "H: expected " + std::to_string(n) + " x 1, got " + shape(H);
  if (C.rows() != 1 || C.cols() != n)
    return "C: expected 1 x " + std::to_string(n) + ", got " + shape(C);
  if (D.rows() != 1 || D.cols() != 1) return "D: expected 1 x 1, got " + shape(D);
  if (!G.allFinite()) return "G: entries must be finite";
  if (!H.allFinite()) return "H: entries must be finite";
  if (!C.allFinite()) return "C: entries must be finite";
  if (!D.allFinite()) return "D: entries must be finite";
  if (!(Ts_s > 0.0) || !std::isfinite(Ts_s)) return "Ts_s: expected a number > 0";
  if (!(input_limit > 0.0)) return "input_limit: expected a number > 0";
  return "";
}

std::string ContinuousMotorModel::check() const {
  const auto n = A.rows();
  if (n < 1 || A.cols() != n) return "A: expected a square matrix, got " + shape(A);
  if (B.rows() != n || B.cols() != 1) return "B: expected " + std::to_string(n) + " x 1, got " + shape(B);
  if (C.rows() != 1 || C.cols() != n) return "C: expected 1 x " + std::to_string(n) + ", got " + shape(C);
  if (D.rows() != 1 || D.cols() != 1) return "D: expected 1 x 1, got " + shape(D);
  if (!A.allFinite()) return "A: entries must be finite";
  if (!B.allFinite()) return "B: entries must be finite";
  if (!C.allFinite()) return "C: entries must be finite";
  if (!D.allFinite()) return "D: entries must be finite";
  return "";
}

double MotorModelParams::dc_gain() const {
  const auto n = G.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  return (C * (I - G).partialPivLu().solve(H) + D)(0, 0);
}

MotorModelParams paper_motor_model() {
  MotorModelParams p;
  p.G.resize(2, 2);
  p.G << 0.6494, 0.0084, -64.6204, 0.5769;
  p.H.resize(2, 1);
  p.H << 0.3506, 64.6204;
  p.C.resize(1, 2);
  p.C << 1.0, 0.0;
  p.D = Eigen::MatrixXd::Zero(1, 1);
  p.Ts_s = 0.01;
  return p;
}

MotorModelParams scaled_motor_model(const MotorModelParams& nominal, double gain_scale, double bandwidth_scale) {
  if (!(gain_scale > 0.0) || !std::isfinite(gain_scale)) throw std::invalid_argument("gain scale must be finite and > 0");
  if (!(bandwidth_scale > 0.0) || !std::isfinite(bandwidth_scale))
    throw std::invalid_argument("bandwidth scale must be finite and > 0");
  MotorModelParams out = nominal;
  if (bandwidth_scale != 1.0) {
    const auto n = nominal.G.rows();
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
    // The principal logarithm is real only when no eigenvalue of G lies on the closed negative
    // real axis; its imaginary parts then stay in (-pi, pi) / Ts (no aliased mode).
    const Eigen::VectorXcd eig = nominal.G.eigenvalues();
    for (Eigen::Index i = 0; i < eig.size(); ++i) {
      const std::complex<double> l = eig(i);
      if (std::abs(l) < 1e-12 || (std::abs(l.imag()) <= 1e-12 * std::max(1.0, std::abs(l)) && l.real() < 0.0))
        throw std::invalid_argument("G has the eigenvalue " + std::to_string(l.real()) +
                                    " on the negative real axis (or zero): the discrete model has no real "
                                    "matrix logarithm, so no continuous model to scale");
    }
    const Eigen::MatrixXd G_minus_I = nominal.G - I;
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(G_minus_I);
    if (!lu.isInvertible()) throw std::invalid_argument("G - I is singular (the model has an integrator)");
    const Eigen::MatrixXd A = nominal.G.log() / nominal.Ts_s;
    const Eigen::MatrixXd B = A * lu.solve(nominal.H);
    // Zero-order hold of (s A, s B) through the exponential of the augmented matrix.
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 1, n + 1);
    M.topLeftCorner(n, n) = bandwidth_scale * A * nominal.Ts_s;
    M.topRightCorner(n, 1) = bandwidth_scale * B * nominal.Ts_s;
    const Eigen::MatrixXd E = M.exp();
    out.G = E.topLeftCorner(n, n);
    out.H = E.topRightCorner(n, 1);
  }
  if (gain_scale != 1.0) {
    out.H *= gain_scale;
    out.D *= gain_scale;
  }
  return out;
}

MotorModelParams discretise_zoh(const ContinuousMotorModel& c, double Ts_s) {
  if (const std::string bad = c.check(); !bad.empty()) throw std::invalid_argument(bad);
  if (!(Ts_s > 0.0) || !std::isfinite(Ts_s)) throw std::invalid_argument("sample time must be finite and > 0");
  const auto n = c.A.rows();
  // Van Loan: the exponential of the augmented matrix holds both integrals of the zero-order hold,
  // G = e^{A Ts} and H = int_0^Ts e^{A s} ds B, without inverting A (an integrator is fine here).
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 1, n + 1);
  M.topLeftCorner(n, n) = c.A * Ts_s;
  M.topRightCorner(n, 1) = c.B * Ts_s;
  const Eigen::MatrixXd E = M.exp();
  MotorModelParams d;
  d.G = E.topLeftCorner(n, n);
  d.H = E.topRightCorner(n, 1);
  d.C = c.C;
  d.D = c.D;
  d.Ts_s = Ts_s;
  if (!d.G.allFinite() || !d.H.allFinite())
    throw std::invalid_argument("the zero-order hold of the model is not finite (A too fast for the sample time)");
  return d;
}

ContinuousMotorModel continuous_equivalent(const MotorModelParams& d) {
  if (const std::string bad = d.check(); !bad.empty()) throw std::invalid_argument(bad);
  const auto n = d.G.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  // The principal logarithm is real only when no eigenvalue of G lies on the closed negative real
  // axis; its eigenvalues' imaginary parts then lie in (-pi, pi) / Ts (the mode is below Nyquist).
  const Eigen::VectorXcd eig = d.G.eigenvalues();
  for (Eigen::Index i = 0; i < eig.size(); ++i) {
    const std::complex<double> l = eig(i);
    if (std::abs(l) < 1e-12)
      throw std::invalid_argument("G has the eigenvalue 0 (a pure delay or a dead-beat mode): no continuous "
                                  "model samples to it, so it cannot be converted to another sample time");
    if (std::abs(l.imag()) <= 1e-12 * std::max(1.0, std::abs(l)) && l.real() < 0.0)
      throw std::invalid_argument("G has the eigenvalue " + std::to_string(l.real()) +
                                  " on the negative real axis: no real matrix logarithm, so no continuous "
                                  "model samples to it and it cannot be converted to another sample time");
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(d.G - I);
  if (!lu.isInvertible())
    throw std::invalid_argument("G - I is singular (an eigenvalue 1: an integrator), which this conversion "
                                "does not handle");
  ContinuousMotorModel c;
  c.A = d.G.log() / d.Ts_s;
  // From G - I = A int_0^Ts e^{A s} ds: H = (G - I) A^-1 B, so B = A (G - I)^-1 H (A and G commute).
  c.B = c.A * lu.solve(d.H);
  c.C = d.C;
  c.D = d.D;
  if (!c.A.allFinite() || !c.B.allFinite()) throw std::invalid_argument("the matrix logarithm of G is not finite");
  return c;
}

MotorModelParams resample_motor_model(const MotorModelParams& d, double Ts_s) {
  if (std::abs(Ts_s - d.Ts_s) <= 1e-12 * d.Ts_s) return d;
  MotorModelParams out = discretise_zoh(continuous_equivalent(d), Ts_s);
  out.input_limit = d.input_limit;
  return out;
}

ContinuousMotorModel continuous_model(const SecondOrderMotor& m) {
  ContinuousMotorModel c;
  const double w2 = m.wn_radps * m.wn_radps;
  c.A.resize(2, 2);
  c.A << 0.0, 1.0, -w2, -2.0 * m.zeta * m.wn_radps;
  c.B.resize(2, 1);
  c.B << 0.0, m.dc_gain * w2;
  c.C.resize(1, 2);
  c.C << 1.0, 0.0;
  c.D = Eigen::MatrixXd::Zero(1, 1);
  return c;
}

ContinuousMotorModel continuous_model(const DcMotorParams& m) {
  // x = [w (wheel), i]: dw/dt = (Kt i - b N w) / (J N),  di/dt = (V - R i - Ke N w) / L,
  // V = V_per_radps u.
  const double N = m.gear_ratio;
  const double v_per_u = m.volts_per_radps();
  ContinuousMotorModel c;
  c.A.resize(2, 2);
  c.A << -m.b_N_m_s / m.J_kg_m2, m.Kt_Nm_per_A / (m.J_kg_m2 * N), -m.Ke_V_s_per_rad * N / m.L_H, -m.R_ohm / m.L_H;
  c.B.resize(2, 1);
  c.B << 0.0, v_per_u / m.L_H;
  c.C.resize(1, 2);
  c.C << 1.0, 0.0;
  c.D = Eigen::MatrixXd::Zero(1, 1);
  return c;
}

MotorResponseSummary summarise(const MotorModelParams& d) {
  MotorResponseSummary s;
  s.dc_gain = d.dc_gain();
  s.poles_z = d.G.eigenvalues();
  s.poles_s.resize(s.poles_z.size());
  for (Eigen::Index i = 0; i < s.poles_z.size(); ++i) s.poles_s(i) = std::log(s.poles_z(i)) / d.Ts_s;
  // The slowest complex pair, else the slowest real pole.
  const auto is_complex = [](std::complex<double> p) { return std::abs(p.imag()) > 1e-9 * std::max(1.0, std::abs(p)); };
  bool any_complex = false;
  for (Eigen::Index i = 0; i < s.poles_s.size(); ++i) any_complex = any_complex || is_complex(s.poles_s(i));
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < s.poles_s.size(); ++i) {
    const std::complex<double> p = s.poles_s(i);
    if (any_complex != is_complex(p) || !(std::abs(p) < best)) continue;
    best = std::abs(p);
    s.wn_radps = std::abs(p);
    s.zeta = std::abs(p) > 0.0 ? -p.real() / std::abs(p) : 1.0;
  }
  return s;
}

const std::vector<std::string>& motor_form_names() {
  static const std::vector<std::string> names = {"discrete", "continuous", "second_order", "dc_motor"};
  return names;
}

const std::vector<ParamSpec>& motor_form_specs(MotorForm form) {
  static const std::vector<ParamSpec> discrete = {
      ParamSpec::number_matrix("G", std::nullopt, "", "state matrix, n x n"),
      ParamSpec::number_list("H", std::nullopt, "", "input matrix, n numbers"),
      ParamSpec::number_list("C", std::nullopt, "", "output row, n numbers"),
      ParamSpec::number("D", 0.0, "", "feed-through"),
      ParamSpec::number("Ts_s", std::nullopt, "s",
                        "sample time; converted (logm, then zero-order hold) when it differs from the control "
                        "period")
          .greater_than(0),
  };
  static const std::vector<ParamSpec> continuous = {
      ParamSpec::number_matrix("A", std::nullopt, "1/s", "state matrix, n x n"),
      ParamSpec::number_list("B", std::nullopt, "", "input matrix, n numbers"),
      ParamSpec::number_list("C", std::nullopt, "", "output row, n numbers; [1, 0] reads state 1 as the wheel speed"),
      ParamSpec::number("D", 0.0, "", "feed-through"),
  };
  static const std::vector<ParamSpec> second_order = {
      ParamSpec::number("wn_radps", std::nullopt, "rad/s", "natural frequency (the paper's motor: 87.7)")
          .greater_than(0),
      ParamSpec::number("zeta", std::nullopt, "", "damping ratio (the paper's motor: 0.049)").at_least(0),
      ParamSpec::number("dc_gain", 1.0, "", "steady wheel speed per unit input (1: u is the commanded speed)")
          .greater_than(0),
  };
  static const std::vector<ParamSpec> dc_motor = {
      ParamSpec::number("R_ohm", std::nullopt, "ohm", "armature resistance").greater_than(0),
      ParamSpec::number("L_H", std::nullopt, "H", "armature inductance").greater_than(0),
      ParamSpec::number("Kt_Nm_per_A", std::nullopt, "N m/A", "torque constant").greater_than(0),
      ParamSpec::number("Ke_V_s_per_rad", std::nullopt, "V s/rad", "back-EMF constant").greater_than(0),
      ParamSpec::number("J_kg_m2", std::nullopt, "kg m^2",
                        "inertia at the motor shaft: rotor plus wheel and gearbox reflected (/ N^2)")
          .greater_than(0),
      ParamSpec::number("b_N_m_s", 0.0, "N m s/rad", "viscous friction at the motor shaft").at_least(0),
      ParamSpec::number("gear_ratio", 1.0, "", "motor speed / wheel speed").greater_than(0),
      ParamSpec::number("voltage_limit_V", std::nullopt, "V",
                        "supply voltage: the input is clamped to +-voltage_limit_V / V_per_radps inside the "
                        "motor (docs/identification.md)")
          .greater_than(0),
  };
  switch (form) {
    case MotorForm::kContinuous: return continuous;
    case MotorForm::kSecondOrder: return second_order;
    case MotorForm::kDcMotor: return dc_motor;
    default: return discrete;
  }
}

namespace {
Eigen::MatrixXd matrix_of(const NumberMatrix& m) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(m.size()), static_cast<Eigen::Index>(m.front().size()));
  for (size_t i = 0; i < m.size(); ++i)
    for (size_t j = 0; j < m[i].size(); ++j) out(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = m[i][j];
  return out;
}
Eigen::MatrixXd column_of(const NumberList& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}
}  // namespace

MotorModelDescription describe_motor(MotorForm form, const ParamSet& k) {
  MotorModelDescription m;
  m.form = form;
  switch (form) {
    case MotorForm::kDiscrete:
      m.discrete.G = matrix_of(k.number_matrix("G"));
      m.discrete.H = column_of(k.number_list("H"));
      m.discrete.C = column_of(k.number_list("C")).transpose();
      m.discrete.D = Eigen::MatrixXd::Constant(1, 1, k.number("D"));
      m.discrete.Ts_s = k.number("Ts_s");
      if (const std::string bad = m.discrete.check(); !bad.empty()) throw std::invalid_argument(bad);
      break;
    case MotorForm::kContinuous:
      m.continuous.A = matrix_of(k.number_matrix("A"));
      m.continuous.B = column_of(k.number_list("B"));
      m.continuous.C = column_of(k.number_list("C")).transpose();
      m.continuous.D = Eigen::MatrixXd::Constant(1, 1, k.number("D"));
      if (const std::string bad = m.continuous.check(); !bad.empty()) throw std::invalid_argument(bad);
      break;
    case MotorForm::kSecondOrder:
      m.second_order = SecondOrderMotor{k.number("wn_radps"), k.number("zeta"), k.number("dc_gain")};
      m.continuous = continuous_model(m.second_order);
      break;
    case MotorForm::kDcMotor:
      m.dc_motor.R_ohm = k.number("R_ohm");
      m.dc_motor.L_H = k.number("L_H");
      m.dc_motor.Kt_Nm_per_A = k.number("Kt_Nm_per_A");
      m.dc_motor.Ke_V_s_per_rad = k.number("Ke_V_s_per_rad");
      m.dc_motor.J_kg_m2 = k.number("J_kg_m2");
      m.dc_motor.b_N_m_s = k.number("b_N_m_s");
      m.dc_motor.gear_ratio = k.number("gear_ratio");
      m.dc_motor.voltage_limit_V = k.number("voltage_limit_V");
      m.continuous = continuous_model(m.dc_motor);
      m.input_limit = m.dc_motor.voltage_limit_V / m.dc_motor.volts_per_radps();
      break;
  }
  return m;
}

MotorModelParams motor_model_at(const MotorModelDescription& m, double period_s) {
  MotorModelParams out = m.form == MotorForm::kDiscrete ? resample_motor_model(m.discrete, period_s)
                                                        : discretise_zoh(m.continuous, period_s);
  out.input_limit = m.input_limit;
  return out;
}

MotorModel::MotorModel(const MotorModelParams& params)
    : params_(params), x_(Eigen::VectorXd::Zero(params.G.rows())) {}

double MotorModel::output(double u) const {
  return (params_.C * x_)(0, 0) + params_.D(0, 0) * std::clamp(u, -params_.input_limit, params_.input_limit);
}

double MotorModel::state_output() const { return (params_.C * x_)(0, 0); }

void MotorModel::advance(double u) {
  x_ = params_.G * x_ + params_.H * std::clamp(u, -params_.input_limit, params_.input_limit);
}

void MotorModel::advance_pieces(const std::vector<std::pair<double, double>>& pieces) {
  if (!continuous_) continuous_ = std::make_shared<const ContinuousMotorModel>(continuous_equivalent(params_));
  constexpr std::size_t kMaxHolds = 8;
  for (const auto& [duration_s, u] : pieces) {
    if (!(duration_s > 0.0)) continue;
    const Hold* hold = nullptr;
    for (const Hold& h : holds_)
      if (h.duration_s == duration_s) hold = &h;
    if (!hold) {
      if (holds_.size() >= kMaxHolds) holds_.erase(holds_.begin());
      const MotorModelParams d = discretise_zoh(*continuous_, duration_s);
      holds_.push_back(Hold{duration_s, d.G, d.H});
      hold = &holds_.back();
    }
    x_ = hold->phi * x_ + hold->gamma * std::clamp(u, -params_.input_limit, params_.input_limit);
  }
}

}  // namespace trackbench
