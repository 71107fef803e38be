#include "controllers/excitation.h"

#include <algorithm>
#include <cmath>

namespace trackbench {

namespace {

// SplitMix64 (Steele, Lea, Flood 2014): spreads a small seed over the register's bits.
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// A non-zero 31-bit register state from a seed.
std::uint32_t register_from(std::uint64_t seed) {
  const auto s = static_cast<std::uint32_t>(splitmix64(seed) & 0x7FFFFFFFu);
  return s == 0 ? 1u : s;
}

// One step of the Fibonacci register of x^31 + x^28 + 1 (a primitive trinomial: period 2^31 - 1);
// returns the output bit.
int lfsr_step(std::uint32_t& r) {
  const std::uint32_t bit = ((r >> 30) ^ (r >> 27)) & 1u;
  r = ((r << 1) | bit) & 0x7FFFFFFFu;
  return static_cast<int>(bit);
}

}  // namespace

ExcitationSignal::ExcitationSignal(const ExcitationParams& p, double period_s) : p_(p), period_s_(period_s) {
  // -3 dB of a random binary signal held Tc: sinc^2(f Tc) = 1/2 at f = 0.443 / Tc.
  clock_ticks_ = std::max<std::int64_t>(1, std::llround(0.443 / (p_.band_hz * period_s_)));
  reset();
}

void ExcitationSignal::reset() {
  lfsr_[0] = register_from(p_.seed);
  lfsr_[1] = register_from(p_.seed ^ 0xD1B54A32D192ED03ull);
  clock_index_ = -1;
  level_[0] = level_[1] = 1.0;
}

double ExcitationSignal::shape(double tau_s, int wheel) {
  switch (p_.signal) {
    case ExcitationParams::Signal::kStep:
      return std::fmod(tau_s, 2.0 * p_.hold_s) < p_.hold_s ? 1.0 : 0.0;
    case ExcitationParams::Signal::kPrbs:
      return level_[wheel];
    case ExcitationParams::Signal::kChirp: {
      // Phase of a linear sweep: 2 pi (f0 tau + (f1 - f0) tau^2 / (2 T)), restarted every T.
      const double tau = std::fmod(tau_s, p_.sweep_s);
      return std::sin(2.0 * M_PI * (p_.f0_hz * tau + (p_.f1_hz - p_.f0_hz) * tau * tau / (2.0 * p_.sweep_s)));
    }
    case ExcitationParams::Signal::kMultisine: {
      const double n = static_cast<double>(p_.frequencies_hz.size());
      double sum = 0.0;
      for (size_t i = 0; i < p_.frequencies_hz.size(); ++i) {
        const double k = static_cast<double>(i + 1);
        sum += std::sin(2.0 * M_PI * p_.frequencies_hz[i] * tau_s - M_PI * k * (k - 1.0) / n);
      }
      return sum / n;
    }
  }
  return 0.0;
}

WheelSpeeds ExcitationSignal::at_tick(std::int64_t k) {
  const double t = static_cast<double>(k) * period_s_;
  // Ticks since the start, counted in whole ticks so the prbs clock does not drift with round-off.
  const std::int64_t start_tick = std::llround(p_.start_s / period_s_);
  if (k < start_tick) return {0.0, 0.0};
  if (p_.signal == ExcitationParams::Signal::kPrbs) {
    const std::int64_t index = (k - start_tick) / clock_ticks_;
    while (clock_index_ < index) {
      for (int w = 0; w < 2; ++w) level_[w] = lfsr_step(lfsr_[w]) ? 1.0 : -1.0;
      ++clock_index_;
    }
  }
  const double tau = t - static_cast<double>(start_tick) * period_s_;
  return {p_.offset.left + p_.amplitude.left * shape(tau, 0), p_.offset.right + p_.amplitude.right * shape(tau, 1)};
}

namespace {

class Excitation final : public Controller {
 public:
  Excitation(const ExcitationParams& p, double period_s) : signal_(p, period_s), period_s_(period_s) {}
  void reset(const Observation&) override { signal_.reset(); }
  Command step(const Observation& obs) override {
    return Command::from_wheels(signal_.at_tick(std::llround(obs.t / period_s_)));
  }

 private:
  ExcitationSignal signal_;
  double period_s_;
};

}  // namespace

ControllerEntry excitation_entry() {
  ControllerEntry e;
  e.name = "excitation";
  e.summary = "open-loop wheel commands for motor identification: step, prbs, chirp or multisine (issue 10)";
  e.params = {
      ParamSpec::string("signal", std::string("prbs"),
                        "step: square wave between offset and offset + amplitude, each level hold_s; prbs: "
                        "+-amplitude about offset, maximum-length sequence, flat to band_hz; chirp: linear sweep "
                        "f0_hz -> f1_hz over sweep_s; multisine: the sines of frequencies_hz (Schroeder phases)")
          .one_of({"step", "prbs", "chirp", "multisine"}),
      ParamSpec::number_list("amplitude", NumberList{5.0, 5.0}, "rad/s",
                             "(left, right) amplitude of the wheel commands; too small and encoder quantisation "
                             "and noise swamp the response, too large and the wheels hit the speed clamp or slip")
          .with_length(2),
      ParamSpec::number_list("offset", NumberList{0.0, 0.0}, "rad/s",
                             "(left, right) added to the signal from start_s (an operating point; 0 crosses zero "
                             "speed, where real gearboxes show backlash and stiction)")
          .with_length(2),
      ParamSpec::number("start_s", 0.0, "s", "the wheels are commanded 0 before this").at_least(0),
      ParamSpec::number("hold_s", 1.0, "s",
                        "step: how long each level is held; longer than the motor's settling time (0.9 s for "
                        "the paper's) so every step shows its whole response")
          .greater_than(0),
      ParamSpec::number("band_hz", 50.0, "Hz",
                        "prbs: -3 dB edge of its spectrum; the level may switch every round(0.443 / (band_hz "
                        "control.period_s)) ticks, at least every tick. Below the motor's bandwidth (14 Hz for "
                        "the paper's) the resonance is poorly excited")
          .greater_than(0),
      ParamSpec::integer("seed", 1, "prbs: start of the shift register (the right wheel's is derived from it)")
          .at_least(0),
      ParamSpec::number("f0_hz", 0.1, "Hz", "chirp: start frequency").greater_than(0),
      ParamSpec::number("f1_hz", 20.0, "Hz", "chirp: end frequency (keep below the Nyquist frequency)").greater_than(0),
      ParamSpec::number("sweep_s", 20.0, "s", "chirp: duration of one sweep (repeated)").greater_than(0),
      ParamSpec::number_list("frequencies_hz", NumberList{0.5, 1.0, 2.0, 4.0, 8.0, 12.0, 16.0, 20.0}, "Hz",
                             "multisine: the sines' frequencies, each with amplitude / N"),
  };
  e.check = [](const ParamSet& p) -> std::string {
    for (double f : p.number_list("frequencies_hz"))
      if (!(f > 0.0)) return "frequencies_hz: every frequency must be > 0, got " + format_value(f);
    return "";
  };
  e.create = [](const ParamSet& p, const ControllerSetup& setup) -> std::unique_ptr<Controller> {
    ExcitationParams x;
    const std::string s = p.string("signal");
    x.signal = s == "step"        ? ExcitationParams::Signal::kStep
               : s == "chirp"     ? ExcitationParams::Signal::kChirp
               : s == "multisine" ? ExcitationParams::Signal::kMultisine
                                  : ExcitationParams::Signal::kPrbs;
    x.amplitude = {p.number_list("amplitude")[0], p.number_list("amplitude")[1]};
    x.offset = {p.number_list("offset")[0], p.number_list("offset")[1]};
    x.start_s = p.number("start_s");
    x.hold_s = p.number("hold_s");
    x.band_hz = p.number("band_hz");
    x.seed = static_cast<std::uint64_t>(p.integer("seed"));
    x.f0_hz = p.number("f0_hz");
    x.f1_hz = p.number("f1_hz");
    x.sweep_s = p.number("sweep_s");
    x.frequencies_hz = p.number_list("frequencies_hz");
    const double nyquist = 0.5 / setup.period_s;
    for (double f : x.frequencies_hz)
      if (f >= nyquist)
        throw std::invalid_argument("frequencies_hz: " + format_value(f) + " Hz is at or above the Nyquist frequency " +
                                    format_value(nyquist) + " Hz of control.period_s");
    if (x.signal == ExcitationParams::Signal::kChirp && std::max(x.f0_hz, x.f1_hz) >= nyquist)
      throw std::invalid_argument("f1_hz: the sweep reaches the Nyquist frequency " + format_value(nyquist) + " Hz");
    return std::make_unique<Excitation>(x, setup.period_s);
  };
  return e;
}

}  // namespace trackbench
