#include "controllers/mppi.h"

#include <algorithm>
#include <cmath>

#include "controllers/horizon.h"
#include "core/kinematics.h"

namespace trackbench {

namespace {

std::uint64_t mppi_splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t mppi_rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

}  // namespace

void MppiRandom::reseed(std::uint64_t seed) {
  std::uint64_t x = seed;
  for (auto& s : s_) s = mppi_splitmix64(x);
}

std::uint64_t MppiRandom::next() {
  const std::uint64_t result = mppi_rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = mppi_rotl(s_[3], 45);
  return result;
}

MppiOptimizer::MppiOptimizer(const MppiParams& p, const ControllerSetup& setup)
    : p_(p), setup_(setup), rng_(setup.seed) {
  const int K = p.batch_size, T = p.time_steps;
  v_ = Sequence::Zero(T);
  w_ = Sequence::Zero(T);
  shift_buffer_ = Sequence::Zero(T);
  for (Samples* a : {&sv_, &sw_, &th_, &c_, &s_, &x_, &y_}) *a = Samples::Zero(K, T);
  costs_ = Eigen::ArrayXf::Zero(K);
  weights_ = Eigen::ArrayXf::Zero(K);
}

void MppiOptimizer::set_sequence(const Sequence& v, const Sequence& omega) {
  v_ = v;
  w_ = omega;
}

void MppiOptimizer::shift(double steps) {
  const int T = p_.time_steps;
  for (Sequence* seq : {&v_, &w_}) {
    for (int i = 0; i < T; ++i) {
      const double at = std::min(i + steps, static_cast<double>(T - 1));
      const int j = static_cast<int>(std::floor(at));
      const double f = at - j;
      const int j1 = std::min(j + 1, T - 1);
      shift_buffer_(i) = static_cast<float>((1.0 - f) * (*seq)(j) + f * (*seq)(j1));
    }
    *seq = shift_buffer_;
  }
}

void MppiOptimizer::iterate(const Pose2& robot, const std::vector<ReferenceSample>& ref) {
  const int K = p_.batch_size, T = p_.time_steps;
  const float dt = static_cast<float>(p_.model_dt);

  // 1. Noise: one 64-bit draw gives the two uniforms of a Box-Muller pair, u1 in (0, 1], u2 in [0, 1).
  //    th_ and c_ hold them for the moment (they are overwritten by the rollout below).
  constexpr float kTwoPow24 = 16777216.0f;
  for (int i = 0; i < T; ++i)
    for (int k = 0; k < K; ++k) {
      const std::uint64_t r = rng_.next();
      th_(k, i) = (static_cast<float>(r >> 40) + 1.0f) / kTwoPow24;
      c_(k, i) = static_cast<float>((r >> 8) & 0xffffffULL) / kTwoPow24;
    }
  th_ = (-2.0f * th_.log()).sqrt();
  c_ *= static_cast<float>(2.0 * M_PI);
  sv_ = (static_cast<float>(p_.vx_std) * th_ * c_.cos()).rowwise() + v_;
  sw_ = (static_cast<float>(p_.wz_std) * th_ * c_.sin()).rowwise() + w_;
  sv_ = sv_.max(static_cast<float>(p_.vx_min)).min(static_cast<float>(p_.vx_max));
  sw_ = sw_.max(static_cast<float>(-p_.wz_max)).min(static_cast<float>(p_.wz_max));
  if (std::isfinite(setup_.max_wheel_speed_radps)) {
    const float reach = static_cast<float>(setup_.geometry.wheel_radius_m * setup_.max_wheel_speed_radps);
    const float b = static_cast<float>(setup_.geometry.half_track_m);
    // c_ as scratch: the factor that brings each sample into the diamond (1 when it is inside).
    c_ = (reach / (sv_.abs() + b * sw_.abs()).max(1e-12f)).min(1.0f);
    sv_ *= c_;
    sw_ *= c_;
  }

  // 2. Rollout: headings after each step, their cosines and sines, then the positions.
  th_.col(0) = static_cast<float>(robot.theta) + dt * sw_.col(0);
  for (int i = 1; i < T; ++i) th_.col(i) = th_.col(i - 1) + dt * sw_.col(i);
  c_ = th_.cos();
  s_ = th_.sin();
  x_.col(0) = (dt * static_cast<float>(std::cos(robot.theta))) * sv_.col(0);
  y_.col(0) = (dt * static_cast<float>(std::sin(robot.theta))) * sv_.col(0);
  for (int i = 1; i < T; ++i) {
    x_.col(i) = x_.col(i - 1) + dt * sv_.col(i) * c_.col(i - 1);
    y_.col(i) = y_.col(i - 1) + dt * sv_.col(i) * s_.col(i - 1);
  }

  // 3. Costs.
  const float wp = static_cast<float>(p_.position_weight), wh = static_cast<float>(p_.heading_weight),
              wt = static_cast<float>(p_.twist_weight);
  costs_.setZero();
  for (int i = 0; i < T; ++i) {
    const ReferenceSample& r = ref[static_cast<std::size_t>(i) + 1];
    const float rx = static_cast<float>(r.pose.x - robot.x), ry = static_cast<float>(r.pose.y - robot.y);
    const float cr = static_cast<float>(std::cos(r.pose.theta)), sr = static_cast<float>(std::sin(r.pose.theta));
    const float vr = static_cast<float>(ref[static_cast<std::size_t>(i)].twist.v);
    const float wr = static_cast<float>(ref[static_cast<std::size_t>(i)].twist.omega);
    costs_ += wp * ((x_.col(i) - rx).square() + (y_.col(i) - ry).square()) +
              wh * (1.0f - (c_.col(i) * cr + s_.col(i) * sr)) +
              wt * ((sv_.col(i) - vr).square() + (sw_.col(i) - wr).square());
    if (p_.vx_std > 0.0)
      costs_ += static_cast<float>(p_.gamma / (p_.vx_std * p_.vx_std)) * v_(i) * (sv_.col(i) - v_(i));
    if (p_.wz_std > 0.0)
      costs_ += static_cast<float>(p_.gamma / (p_.wz_std * p_.wz_std)) * w_(i) * (sw_.col(i) - w_(i));
  }

  // 4. Softmax weights and the update.
  const float inv_temperature = static_cast<float>(1.0 / p_.temperature);
  weights_ = (-inv_temperature * (costs_ - costs_.minCoeff())).exp();
  weights_ /= weights_.sum();
  v_.matrix().noalias() = weights_.matrix().transpose() * sv_.matrix();
  w_.matrix().noalias() = weights_.matrix().transpose() * sw_.matrix();
}

ReferenceSample mppi_reference_at(const Observation& obs, const std::vector<ReferenceSample>& horizon,
                                  double period_s, double tau) {
  const auto sample = [&](int j) -> const ReferenceSample& {
    if (j <= 0 || horizon.empty()) return obs.reference;
    return horizon[static_cast<std::size_t>(std::min(j, static_cast<int>(horizon.size()))) - 1];
  };
  double f = tau / period_s;
  if (std::abs(f - std::round(f)) < 1e-9) f = std::round(f);
  const int j = static_cast<int>(std::floor(f));
  const double a = f - j;
  const ReferenceSample& s0 = sample(j);
  if (a == 0.0) return s0;
  const ReferenceSample& s1 = sample(j + 1);
  ReferenceSample r;
  r.t = obs.t + tau;
  r.pose.x = s0.pose.x + a * (s1.pose.x - s0.pose.x);
  r.pose.y = s0.pose.y + a * (s1.pose.y - s0.pose.y);
  r.pose.theta = wrap_angle(s0.pose.theta + a * wrap_angle(s1.pose.theta - s0.pose.theta));
  r.twist.v = s0.twist.v + a * (s1.twist.v - s0.twist.v);
  r.twist.omega = s0.twist.omega + a * (s1.twist.omega - s0.twist.omega);
  return r;
}

MppiController::MppiController(const MppiParams& p, const ControllerSetup& setup)
    : p_(p),
      setup_(setup),
      opt_(p, setup),
      samples_(static_cast<int>(std::ceil(p.time_steps * p.model_dt / setup.period_s - 1e-9))) {
  ref_.resize(static_cast<std::size_t>(p.time_steps) + 1);
}

void MppiController::reset(const Observation&) {
  opt_.reseed(setup_.seed);
  started_ = false;
}

Command MppiController::step(const Observation& obs) {
  const std::vector<ReferenceSample> horizon = complete_horizon(obs, samples_, setup_.period_s);
  for (int i = 0; i <= p_.time_steps; ++i)
    ref_[static_cast<std::size_t>(i)] = mppi_reference_at(obs, horizon, setup_.period_s, i * p_.model_dt);

  if (!started_) {
    MppiOptimizer::Sequence v(p_.time_steps), w(p_.time_steps);
    for (int i = 0; i < p_.time_steps; ++i) {
      v(i) = static_cast<float>(std::clamp(ref_[static_cast<std::size_t>(i)].twist.v, p_.vx_min, p_.vx_max));
      w(i) = static_cast<float>(std::clamp(ref_[static_cast<std::size_t>(i)].twist.omega, -p_.wz_max, p_.wz_max));
    }
    opt_.set_sequence(v, w);
    started_ = true;
  } else {
    opt_.shift(setup_.period_s / p_.model_dt);
  }
  for (int it = 0; it < p_.iteration_count; ++it) opt_.iterate(obs.pose, ref_);
  return Command::from_twist({static_cast<double>(opt_.v()(0)), static_cast<double>(opt_.omega()(0))});
}

ControllerEntry mppi_entry() {
  const MppiParams def;
  ControllerEntry e;
  e.name = "mppi";
  e.summary = "model predictive path integral control with Nav2's MPPI structure, scored against the timed reference";
  e.params = {
      ParamSpec::integer("batch_size", def.batch_size, "K: sampled control sequences per iteration (Nav2: 1000)")
          .at_least(1)
          .at_most(100000),
      ParamSpec::integer("time_steps", def.time_steps, "T: steps of model_dt in the horizon (Nav2: 56)")
          .at_least(1)
          .at_most(1000),
      ParamSpec::number("model_dt", def.model_dt, "s",
                        "step of the rollouts; the horizon is time_steps * model_dt (Nav2: 0.05, the control period)")
          .greater_than(0)
          .at_most(1),
      ParamSpec::integer("iteration_count", def.iteration_count, "sample-and-update rounds per tick (Nav2: 1)")
          .at_least(1)
          .at_most(100),
      ParamSpec::number("temperature", def.temperature, "",
                        "softmax temperature of the update: small picks the best sample, large averages them all")
          .greater_than(0),
      ParamSpec::number("gamma", def.gamma, "",
                        "weight of Nav2's control cost gamma / std^2 sum (u_k - u) u (the information-theoretic term)")
          .at_least(0),
      ParamSpec::number("vx_std", def.vx_std, "m/s", "standard deviation of the noise on v").at_least(0),
      ParamSpec::number("wz_std", def.wz_std, "rad/s", "standard deviation of the noise on omega").at_least(0),
      ParamSpec::number("vx_max", def.vx_max, "m/s", "greatest forward speed of a sample"),
      ParamSpec::number("vx_min", def.vx_min, "m/s", "least (most backward) speed of a sample; at most vx_max"),
      ParamSpec::number("wz_max", def.wz_max, "rad/s", "greatest |omega| of a sample").greater_than(0),
      ParamSpec::number("position_weight", def.position_weight, "1/m^2",
                        "cost per step of the squared distance to the reference at the same time")
          .at_least(0),
      ParamSpec::number("heading_weight", def.heading_weight, "",
                        "cost per step of 1 - cos(heading error) to the reference at the same time")
          .at_least(0),
      ParamSpec::number("twist_weight", def.twist_weight, "s^2/m^2",
                        "cost per step of (v - v_r)^2 + (omega - omega_r)^2: effort away from the feed-forward")
          .at_least(0),
  };
  e.check = [](const ParamSet& p) -> std::string {
    if (p.number("vx_min") > p.number("vx_max"))
      return "vx_min: must not exceed vx_max (" + format_value(p.number("vx_min")) + " > " +
             format_value(p.number("vx_max")) + ")";
    return "";
  };
  e.create = [](const ParamSet& p, const ControllerSetup& setup) -> std::unique_ptr<Controller> {
    MppiParams m;
    m.batch_size = static_cast<int>(p.integer("batch_size"));
    m.time_steps = static_cast<int>(p.integer("time_steps"));
    m.model_dt = p.number("model_dt");
    m.iteration_count = static_cast<int>(p.integer("iteration_count"));
    m.temperature = p.number("temperature");
    m.gamma = p.number("gamma");
    m.vx_std = p.number("vx_std");
    m.wz_std = p.number("wz_std");
    m.vx_max = p.number("vx_max");
    m.vx_min = p.number("vx_min");
    m.wz_max = p.number("wz_max");
    m.position_weight = p.number("position_weight");
    m.heading_weight = p.number("heading_weight");
    m.twist_weight = p.number("twist_weight");
    return std::make_unique<MppiController>(m, setup);
  };
  return e;
}

}  // namespace trackbench
