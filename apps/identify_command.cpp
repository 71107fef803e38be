#include "apps/identify_command.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "apps/plot_command.h"
#include "core/error.h"
#include "identification/csv_log.h"
#include "identification/identify.h"
#include "sim/install_paths.h"
#include "sim/metrics.h"
#include "sim/run.h"
#include "sim/scenario.h"

namespace fs = std::filesystem;

namespace trackbench {

namespace {

// What identify accepts. A sample time outside [10 us, 10 s] is not a motor log in seconds (a
// period of 1e-300 s made the step response 1.5e300 samples long: it never returned). Above a
// million rows (2.8 h at 10 ms) the 18 candidate fits per model take minutes: cut the log.
constexpr double kMinPeriod_s = 1e-5, kMaxPeriod_s = 10.0;
constexpr std::size_t kMaxRows = 1000000;
constexpr std::size_t kProgressRows = 100000;  // from here on, progress lines on stderr

struct NamedModel {
  std::string name;  // "left", "right", "motor" (all channels)
  std::string file;  // motor_left.yaml, motor.yaml
  std::vector<std::string> channels;
  ident::Identified result;
};

// Shortest round-trip text; not-a-number and infinities by name (number_to_text writes JSON's null).
std::string text(double v) {
  return std::isfinite(v) ? number_to_text(v) : std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf";
}

// In JSON a number that is not finite is null (number_to_text), and the writer puts the reason
// beside it: strict JSON readers (python's json with parse_constant raising) accept every file.
using NumberText = std::string (*)(double);
std::string matrix_text(const Eigen::MatrixXd& m, NumberText t = text) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    s += i ? ", [" : "[";
    for (Eigen::Index j = 0; j < m.cols(); ++j) s += (j ? ", " : "") + t(m(i, j));
    s += "]";
  }
  return s + "]";
}
std::string column_text(const Eigen::MatrixXd& m, NumberText t = text) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < m.size(); ++i) s += (i ? ", " : "") + t(m(i));
  return s + "]";
}
std::string list_json(const std::vector<double>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + number_to_text(v[i]);
  return s + "]";
}
std::string json_number(double v) { return number_to_text(v); }
// `"key": v` and, when v is not finite, `"key_note": why` beside it.
std::string json_field(const std::string& key, double v, const std::string& why) {
  std::string s = json_string(key) + ": " + number_to_text(v);
  if (!std::isfinite(v)) s += ", " + json_string(key + "_note") + ": " + json_string(text(v) + ": " + why);
  return s;
}
bool real_pole(std::complex<double> p) { return std::abs(p.imag()) <= 1e-9 * std::max(1.0, std::abs(p)); }

// The poles in s, one [re, im] each; a pole with no continuous-time equivalent is null, and
// `notes` gets one reason per pole ("" where it has one).
std::string poles_s_json(const ident::Identified& r, std::vector<std::string>& notes) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < r.summary.poles_z.size(); ++i) {
    const std::complex<double> z = r.summary.poles_z(i), p = r.summary.poles_s(i);
    std::string why;
    if (std::abs(z) <= ident::kPoleAtZero)
      why = "a pole at z = 0 has no continuous-time equivalent (s = log(z) / Ts is -inf)";
    else if (real_pole(z) && z.real() < 0.0)
      why = "a pole on the negative real axis of z has no real continuous-time equivalent";
    else if (!std::isfinite(p.real()) || !std::isfinite(p.imag()))
      why = "log(z) / Ts is not finite";
    notes.push_back(why);
    s += i ? ", " : "";
    s += why.empty() ? "[" + number_to_text(p.real()) + ", " + number_to_text(p.imag()) + "]" : "null";
  }
  return s + "]";
}
std::string complex_list_json(const Eigen::VectorXcd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i)
    s += (i ? ", [" : "[") + number_to_text(v(i).real()) + ", " + number_to_text(v(i).imag()) + "]";
  return s + "]";
}
const char* status_name(ident::Candidate::Status s) {
  switch (s) {
    case ident::Candidate::Status::kFitted:
      return "fitted";
    case ident::Candidate::Status::kRankDeficient:
      return "rejected: least-squares rank deficient (over-parameterised for the data)";
    case ident::Candidate::Status::kTooShort:
      return "rejected: the record is too short for this order";
  }
  return "";
}
const char* doubt_name(ident::Doubt::Kind k) {
  switch (k) {
    case ident::Doubt::Kind::kPoleAtZero:
      return "pole_at_zero";
    case ident::Doubt::Kind::kFastPole:
      return "fast_pole";
    case ident::Doubt::Kind::kNegativeRealPole:
      return "negative_real_pole";
    case ident::Doubt::Kind::kCancelledPole:
      return "cancelled_pole";
    case ident::Doubt::Kind::kUndetermined:
      return "undetermined_parameters";
    case ident::Doubt::Kind::kSearchPrefersOther:
      return "search_prefers_other";
  }
  return "";
}
std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string model_yaml(const NamedModel& m, const IdentifyRequest& req, double Ts) {
  const ident::Identified& r = m.result;
  std::ostringstream o;
  o << "# Identified by `trackbench identify` from " << fs::absolute(req.log).string() << "\n"
    << "# channels: ";
  for (size_t i = 0; i < m.channels.size(); ++i) o << (i ? ", " : "") << m.channels[i];
  o << "; order " << r.oe.order << (r.order_searched ? " (chosen)" : " (given)") << ", structure " << req.structure
    << "; output-error fit on validation data:";
  for (const auto& c : r.channels) o << " " << c.name << " " << fixed(c.fit_validation_pct, 2) << " %";
  o << "\n# dynamics: " << ident::dynamics_text(r.model) << "\n"
    << "# basis: " << r.basis << "\n";
  for (const auto& d : r.doubts) o << "# warning: " << d.text << "\n";
  if (r.oe.delay > 0)
    o << "# The log showed an input delay of " << r.oe.delay << " tick(s) (the link or the board's\n"
      << "# loop, not the motor); it is not part of this model (docs/identification.md).\n";
  o << "G: " << matrix_text(r.model.G) << "\n"
    << "H: " << column_text(r.model.H) << "\n"
    << "C: " << column_text(r.model.C) << "\n"
    << "D: 0.0\n"
    << "Ts_s: " << text(Ts) << "\n";
  return o.str();
}

std::string model_json(const NamedModel& m, const std::string& structure) {
  const ident::Identified& r = m.result;
  std::ostringstream o;
  o << "    {\n      \"name\": " << json_string(m.name) << ",\n      \"file\": " << json_string(m.file)
    << ",\n      \"channels\": [";
  for (size_t i = 0; i < m.channels.size(); ++i) o << (i ? ", " : "") << json_string(m.channels[i]);
  o << "],\n      \"order\": " << r.oe.order << ",\n      \"order_chosen\": " << (r.order_searched ? "true" : "false")
    << ",\n      \"delay_ticks\": " << r.oe.delay
    << ",\n      \"delay_chosen\": " << (r.delay_searched ? "true" : "false")
    << ",\n      \"delay_in_model_file\": false"
    << ",\n      \"selection\": {\"criterion\": "
    << json_string("N_v ln(V_v / N_v) + 2 n ln(N_v) on the validation output error (lower is better)")
    << ", \"candidates\": [";
  for (size_t i = 0; i < r.candidates.size(); ++i) {
    const auto& c = r.candidates[i];
    const bool fitted = c.status == ident::Candidate::Status::kFitted;
    o << (i ? ",\n        " : "\n        ") << "{\"order\": " << c.order << ", \"delay_ticks\": " << c.delay
      << ", \"status\": " << json_string(status_name(c.status)) << ", \"rank\": " << c.rank
      << ", \"validation_cost\": " << (fitted ? number_to_text(c.validation_cost) : "null")
      << ", \"criterion\": " << (fitted ? number_to_text(c.criterion) : "null")
      << ", \"validation_fit_pct\": " << (fitted ? number_to_text(c.fit_validation_pct) : "null")
      << ", \"chosen\": " << (fitted && c.order == r.oe.order && c.delay == r.oe.delay ? "true" : "false") << "}";
  }
  o << "]}"
    << ",\n      \"G\": " << matrix_text(r.model.G, json_number)
    << ",\n      \"H\": " << column_text(r.model.H, json_number)
    << ",\n      \"C\": " << column_text(r.model.C, json_number) << ",\n      \"D\": 0"
    << ",\n      \"basis\": " << json_string(r.basis) << ",\n      \"structure\": " << json_string(structure)
    << ",\n      \"dynamics\": " << json_string(ident::dynamics_text(r.model))
    << ",\n      \"poles_z\": " << complex_list_json(r.summary.poles_z);
  std::vector<std::string> notes;
  o << ",\n      \"poles_s\": " << poles_s_json(r, notes);
  bool any_note = false;
  for (const auto& n : notes) any_note = any_note || !n.empty();
  if (any_note) {
    o << ",\n      \"poles_s_note\": [";
    for (size_t i = 0; i < notes.size(); ++i)
      o << (i ? ", " : "") << (notes[i].empty() ? "null" : json_string(notes[i]));
    o << "]";
  }
  // Time constants of the real poles, wn and zeta of the complex pairs: never both for one pole.
  o << ",\n      \"time_constants_s\": [";
  bool first = true, any_complex = false;
  for (Eigen::Index i = 0; i < r.summary.poles_z.size(); ++i) {
    const std::complex<double> z = r.summary.poles_z(i);
    if (!real_pole(z)) {
      any_complex = true;
      continue;
    }
    o << (first ? "" : ", ")
      << (notes[static_cast<size_t>(i)].empty() ? number_to_text(-1.0 / r.summary.poles_s(i).real()) : "null");
    first = false;
  }
  o << "]";
  // The slowest complex pair's wn and zeta; null when every pole is real (the summary used to
  // report the slowest real pole as wn with zeta 1, which rebuilds another model).
  double wn = std::numeric_limits<double>::quiet_NaN(), zeta = wn;
  for (Eigen::Index i = 0; i < r.summary.poles_z.size(); ++i) {
    const std::complex<double> z = r.summary.poles_z(i), p = r.summary.poles_s(i);
    if (real_pole(z) || !notes[static_cast<size_t>(i)].empty()) continue;
    if (std::isnan(wn) || std::abs(p) < wn) {
      wn = std::abs(p);
      zeta = -p.real() / std::abs(p);
    }
  }
  const std::string no_pair =
      any_complex ? "the complex poles have no continuous-time equivalent" : "every pole is real: see time_constants_s";
  o << ",\n      " << json_field("wn_radps", wn, no_pair) << ",\n      " << json_field("zeta", zeta, no_pair)
    << ",\n      " << json_field("dc_gain", r.summary.dc_gain, "a pole at z = 1 (an integrator) has no DC gain")
    << ",\n      \"mode_share\": " << list_json(r.mode_share) << ",\n      \"parameters\": [";
  std::string undetermined;
  for (size_t i = 0; i < r.parameters.size(); ++i) {
    const auto& q = r.parameters[i];
    o << (i ? ", " : "") << "{\"name\": " << json_string(q.name) << ", \"value\": " << number_to_text(q.value)
      << ", \"standard_error\": " << number_to_text(q.standard_error)
      << ", \"determined\": " << (q.determined ? "true" : "false") << "}";
    if (!q.determined) undetermined += (undetermined.empty() ? "" : ", ") + json_string(q.name);
  }
  o << "],\n      \"undetermined\": [" << undetermined << "],\n      \"doubts\": [";
  for (size_t i = 0; i < r.doubts.size(); ++i)
    o << (i ? ", " : "") << "{\"kind\": " << json_string(doubt_name(r.doubts[i].kind))
      << ", \"text\": " << json_string(r.doubts[i].text) << "}";
  o << "]"
    << ",\n      \"arx\": {\"a\": " << list_json(r.arx.a) << ", \"b\": " << list_json(r.arx.b) << ", "
    << json_field("cost", r.cost_arx, "the least-squares model is unstable: its simulated output diverges") << "}"
    << ",\n      \"output_error\": {\"a\": " << list_json(r.oe.a) << ", \"b\": " << list_json(r.oe.b) << ", "
    << json_field("cost", r.cost_oe, "the simulated output diverges") << ", \"iterations\": " << r.iterations
    << ", \"converged\": " << (r.converged ? "true" : "false") << "}"
    << ",\n      \"fit\": {";
  for (size_t i = 0; i < r.channels.size(); ++i) {
    const auto& c = r.channels[i];
    const std::string why = "the output is constant over this part (or the model diverges): no fit";
    o << (i ? ", " : "") << json_string(c.name) << ": {" << json_field("estimation_pct", c.fit_estimation_pct, why)
      << ", " << json_field("validation_pct", c.fit_validation_pct, why)
      << ", \"estimation_samples\": " << c.estimation_samples << ", \"validation_samples\": " << c.validation_samples
      << "}";
  }
  o << "}\n    }";
  return o.str();
}

// A table of the candidates: one row per order, one column per delay, the criterion in each cell
// ("*" the chosen one; "rank": rejected, collinear regressors; "short": too few samples).
std::string candidates_table(const ident::Identified& r) {
  int d_min = 1 << 30, d_max = -1;
  std::vector<int> orders;
  for (const auto& c : r.candidates) {
    d_min = std::min(d_min, c.delay);
    d_max = std::max(d_max, c.delay);
    if (std::find(orders.begin(), orders.end(), c.order) == orders.end()) orders.push_back(c.order);
  }
  std::string out = "    order";
  char cell[64];
  for (int d = d_min; d <= d_max; ++d) {
    std::snprintf(cell, sizeof cell, " %12s", ("delay " + std::to_string(d)).c_str());
    out += cell;
  }
  out += "\n";
  for (int n : orders) {
    std::snprintf(cell, sizeof cell, "    %5d", n);
    out += cell;
    for (int d = d_min; d <= d_max; ++d) {
      std::string v = "-";
      for (const auto& c : r.candidates)
        if (c.order == n && c.delay == d) {
          if (c.status == ident::Candidate::Status::kRankDeficient)
            v = "rank " + std::to_string(c.rank) + "<" + std::to_string(2 * n);
          else if (c.status == ident::Candidate::Status::kTooShort)
            v = "short";
          else
            v = fixed(c.criterion, 1) + (c.order == r.oe.order && c.delay == r.oe.delay ? "*" : " ");
        }
      std::snprintf(cell, sizeof cell, " %12s", v.c_str());
      out += cell;
    }
    out += "\n";
  }
  return out;
}

// Why the chosen candidate won: the runner-up and how much worse it is.
std::string choice_text(const ident::Identified& r) {
  const ident::Candidate* second = nullptr;
  const ident::Candidate* chosen = nullptr;
  for (const auto& c : r.candidates) {
    if (c.status != ident::Candidate::Status::kFitted) continue;
    if (c.order == r.oe.order && c.delay == r.oe.delay)
      chosen = &c;
    else if (!second || c.criterion < second->criterion)
      second = &c;
  }
  if (!chosen) return "";
  std::string s = "order " + std::to_string(chosen->order) + ", delay " + std::to_string(chosen->delay) +
                  ": criterion " + fixed(chosen->criterion, 1) + ", validation fit " +
                  fixed(chosen->fit_validation_pct, 2) + " %";
  if (second)
    s += "; next best order " + std::to_string(second->order) + " delay " + std::to_string(second->delay) + " (+" +
         fixed(second->criterion - chosen->criterion, 1) + ", fit " + fixed(second->fit_validation_pct, 2) + " %)";
  int rejected = 0;
  for (const auto& c : r.candidates) rejected += c.status != ident::Candidate::Status::kFitted;
  if (rejected) s += "; " + std::to_string(rejected) + " rejected without a fit (rank: over-parameterised)";
  return s;
}

}  // namespace

int run_identify(const IdentifyRequest& req) {
  // ---- everything checked before anything is written ----
  if (req.order_given && (req.order < 1 || req.order > 3))
    throw ConfigError("--order " + std::to_string(req.order) + ": expected 1, 2 or 3");
  if (req.structure != "free" && req.structure != "second_order")
    throw ConfigError("--structure " + req.structure + ": expected free or second_order");
  if (req.structure == "second_order" && req.order_given && req.order != 2)
    throw ConfigError("--structure second_order: has order 2, got --order " + std::to_string(req.order));
  int delay = -1;
  if (req.delay != "auto") {
    std::size_t used = 0;
    try {
      delay = std::stoi(req.delay, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != req.delay.size() || delay < 0 || delay > 50)
      throw ConfigError("--delay " + req.delay + ": expected a whole number of ticks 0 to 50, or auto");
  }
  if (!(req.estimation_fraction > 0.0 && req.estimation_fraction < 1.0))
    throw ConfigError("--split " + text(req.estimation_fraction) + ": expected the estimation share, in (0, 1)");
  if (req.period_s > 0.0 && !(req.period_s >= kMinPeriod_s && req.period_s <= kMaxPeriod_s))
    throw ConfigError("--period " + text(req.period_s) + ": expected a sample time from " + text(kMinPeriod_s) +
                      " to " + text(kMaxPeriod_s) + " s");
  std::error_code ec;
  if (!fs::is_regular_file(req.log, ec)) throw ConfigError(req.log + ": no such file");

  std::vector<std::string> specs = req.columns.empty() ? std::vector<std::string>{"ul:wl", "ur:wr"} : req.columns;
  std::vector<std::string> names;
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const auto& s : specs) {
    const auto colon = s.find(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == s.size() ||
        s.find(':', colon + 1) != std::string::npos)
      throw ConfigError("--columns " + s + ": expected INPUT:OUTPUT, two column names, e.g. ul:wl");
    pairs.emplace_back(s.substr(0, colon), s.substr(colon + 1));
    names.push_back(pairs.back().first);
    names.push_back(pairs.back().second);
  }
  const bool need_time = !(req.period_s > 0.0);
  if (need_time) names.push_back(req.time_column);
  ident::CsvColumns cols;
  try {
    cols = ident::read_csv_columns(req.log, names, kMaxRows);
  } catch (const std::invalid_argument& e) {
    std::string what = e.what();
    if (what.find(": too long: ") != std::string::npos)
      what += "; identify takes at most " + std::to_string(kMaxRows) +
              " (each channel is fitted for up to 18 orders and delays); cut or decimate the log";
    if (need_time && what.find("column '" + req.time_column + "'") != std::string::npos)
      what += "; give the sample time with --period";
    throw ConfigError(what);
  }
  const std::size_t rows = cols.rows();
  double Ts = req.period_s;
  if (need_time) {
    const std::vector<double>& t = cols.values.back();
    if (rows < 2) throw ConfigError(req.log + ": too short: " + std::to_string(rows) + " data rows");
    Ts = (t.back() - t.front()) / static_cast<double>(rows - 1);
    for (std::size_t k = 1; k < rows; ++k)
      if (!(std::abs((t[k] - t[k - 1]) - Ts) <= 1e-6 * Ts + 1e-9))
        throw ConfigError(req.log + ": column '" + req.time_column + "': not evenly sampled (row " +
                          std::to_string(k + 1) + ": step " + text(t[k] - t[k - 1]) + " s, mean " + text(Ts) +
                          " s); resample the log or give --period");
    if (!(Ts > 0.0)) throw ConfigError(req.log + ": column '" + req.time_column + "': time does not increase");
    if (!(Ts >= kMinPeriod_s && Ts <= kMaxPeriod_s))
      throw ConfigError(req.log + ": column '" + req.time_column + "': sample time " + text(Ts) + " s, outside " +
                        text(kMinPeriod_s) + " to " + text(kMaxPeriod_s) +
                        " s (is the column in seconds?); give --period");
  }
  std::vector<ident::Channel> channels;
  for (size_t i = 0; i < pairs.size(); ++i)
    channels.push_back({pairs[i].second, cols.values[2 * i], cols.values[2 * i + 1]});

  // A model to score on the same data (e.g. models/motor_paper.yaml against a floor run): its
  // output simulated from the input alone, as a scenario would run it (no delay).
  struct ReferenceScore {
    std::string name;
    double fit_estimation_pct, fit_validation_pct, rms_radps;
    std::vector<double> y;  // its simulated output
  };
  std::vector<ReferenceScore> reference_scores;
  if (!req.reference_model.empty()) {
    const MotorModelParams ref = load_motor_model(resolve_data_path(req.reference_model), Ts);
    for (const auto& c : channels) {
      MotorModel motor(ref);
      std::vector<double> y;
      for (double u : c.u) {
        y.push_back(motor.output(u));
        motor.advance(u);
      }
      const auto est = static_cast<std::size_t>(std::floor(req.estimation_fraction * static_cast<double>(rows)));
      double ss = 0.0;
      for (std::size_t k = 0; k < rows; ++k) ss += (c.y[k] - y[k]) * (c.y[k] - y[k]);
      reference_scores.push_back({c.name, ident::fit_percent(c.y, y, 0, est), ident::fit_percent(c.y, y, est, rows),
                                  std::sqrt(ss / static_cast<double>(rows)), y});
    }
  }

  ident::IdentifyOptions opt;
  opt.order = req.order_given ? req.order : -1;
  opt.structure = req.structure == "second_order" ? ident::IdentifyOptions::Structure::kSecondOrder
                                                  : ident::IdentifyOptions::Structure::kFree;
  opt.delay = delay;
  opt.estimation_fraction = req.estimation_fraction;
  opt.Ts_s = Ts;
  std::vector<NamedModel> models;
  // A long record takes a while (every candidate order and delay is fitted): say so on stderr,
  // with the time each model took and an estimate of the rest.
  const bool long_input = rows >= kProgressRows;
  const auto started = std::chrono::steady_clock::now();
  const std::size_t total_work = channels.size() > 1 ? 2 * channels.size() : 1;  // shared model: all channels
  std::size_t work_done = 0;
  if (long_input)
    std::fprintf(stderr, "identify %s: %zu rows x %zu channel(s): fitting every candidate order and delay per model\n",
                 req.log.c_str(), rows, channels.size());
  const auto fit = [&](const std::string& name, const std::string& file, const std::vector<ident::Channel>& chans) {
    NamedModel m{name, file, {}, {}};
    for (const auto& c : chans) m.channels.push_back(c.name);
    try {
      m.result = ident::identify(chans, opt);
      work_done += chans.size();
      if (long_input) {
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        std::fprintf(stderr, "identify: model %s done, %.1f s elapsed, about %.0f s to go\n", name.c_str(), elapsed,
                     elapsed / static_cast<double>(work_done) * static_cast<double>(total_work - work_done));
      }
    } catch (const std::invalid_argument& e) {
      std::string what = e.what();
      // Name the column the message is about.
      for (size_t i = 0; i < pairs.size(); ++i)
        if (what.rfind(pairs[i].second + ":", 0) == 0) {
          const bool about_input = what.find("input") != std::string::npos;
          what =
              "column '" + (about_input ? pairs[i].first : pairs[i].second) + "'" + what.substr(pairs[i].second.size());
        }
      throw ConfigError(req.log + ": " + what);
    }
    models.push_back(std::move(m));
  };
  for (const auto& c : channels) fit(c.name, "motor_" + c.name + ".yaml", {c});
  if (channels.size() > 1)
    fit("motor", "motor.yaml", channels);
  else
    models.front().file = "motor.yaml";

  // ---- outputs ----
  const std::string out =
      req.out_dir.empty() ? (fs::path(req.log).parent_path() / "identification").string() : req.out_dir;
  fs::create_directories(out);
  for (const auto& m : models) write_file_atomically(out, m.file, model_yaml(m, req, Ts));
  {
    std::ostringstream j;
    j << "{\n  \"log\": " << json_string(fs::absolute(req.log).string()) << ",\n  \"Ts_s\": " << number_to_text(Ts)
      << ",\n  \"rows\": " << rows
      << ",\n  \"order\": " << (req.order_given ? std::to_string(req.order) : std::string("\"auto\""))
      << ",\n  \"delay\": " << json_string(req.delay)
      << ",\n  \"estimation_fraction\": " << number_to_text(req.estimation_fraction) << ",\n  \"models\": [\n";
    for (size_t i = 0; i < models.size(); ++i) j << (i ? ",\n" : "") << model_json(models[i], req.structure);
    j << "\n  ]";
    if (!reference_scores.empty()) {
      j << ",\n  \"reference_model\": {\"file\": " << json_string(resolve_data_path(req.reference_model))
        << ", \"fit\": {";
      for (size_t i = 0; i < reference_scores.size(); ++i) {
        const auto& r = reference_scores[i];
        const std::string why = "the output is constant over this part (or the model diverges): no fit";
        j << (i ? ", " : "") << json_string(r.name) << ": {" << json_field("estimation_pct", r.fit_estimation_pct, why)
          << ", " << json_field("validation_pct", r.fit_validation_pct, why) << ", "
          << json_field("rms_error_radps", r.rms_radps, "the model diverges on this input") << "}";
      }
      j << "}}";
    }
    j << "\n}\n";
    write_file_atomically(out, "identification.json", j.str());
  }
  {
    // Measured and simulated output per channel, from the channel's own model and the shared one.
    const NamedModel& shared = models.back();
    std::ostringstream c;
    c << "t";
    for (size_t i = 0; i < channels.size(); ++i)
      c << ",u_" << channels[i].name << ",y_" << channels[i].name << ",yhat_" << channels[i].name << ",yhat_shared_"
        << channels[i].name << (reference_scores.empty() ? "" : ",yref_" + channels[i].name);
    c << "\n";
    for (std::size_t k = 0; k < rows; ++k) {
      c << text(static_cast<double>(k) * Ts);
      for (size_t i = 0; i < channels.size(); ++i)
        c << "," << text(channels[i].u[k]) << "," << text(channels[i].y[k]) << ","
          << text(models[i].result.channels[0].y_simulated[k]) << "," << text(shared.result.channels[i].y_simulated[k])
          << (reference_scores.empty() ? "" : "," + text(reference_scores[i].y[k]));
      c << "\n";
    }
    write_file_atomically(out, "identification.csv", c.str());
    std::ostringstream s;
    const auto samples = static_cast<std::size_t>(std::llround(1.5 / Ts)) + 1;
    s << "t";
    for (const auto& m : models) s << "," << m.name;
    s << "\n";
    std::vector<std::vector<double>> steps;
    for (const auto& m : models) steps.push_back(ident::step_response(m.result.model, samples));
    for (std::size_t k = 0; k < samples; ++k) {
      s << text(static_cast<double>(k) * Ts);
      for (const auto& st : steps) s << "," << text(st[k]);
      s << "\n";
    }
    write_file_atomically(out, "step_response.csv", s.str());
  }

  if (!req.quiet) {
    std::printf("identify %s: Ts = %s s, %zu samples per channel, estimation %zu / validation %zu\n", req.log.c_str(),
                text(Ts).c_str(), rows, models.front().result.channels.front().estimation_samples,
                models.front().result.channels.front().validation_samples);
    const ident::Identified& any = models.front().result;
    if (any.candidates.size() > 1)
      std::printf(
          "%s and %s chosen together on the validation data: least J = N_v ln(V_v / N_v) + 2 n ln(N_v), "
          "V_v the squared output error over the N_v validation samples (docs/identification.md)\n",
          any.order_searched ? "order (1 to 3)" : ("order " + std::to_string(any.oe.order) + " as given,").c_str(),
          any.delay_searched ? "delay (0 to 5 ticks)"
                             : ("delay " + std::to_string(any.oe.delay) + " as given").c_str());
    std::printf("%-8s %-14s %5s %5s %10s %10s  %s\n", "model", "file", "order", "delay", "fit est %", "fit val %",
                "dynamics (continuous-time equivalent)");
    for (const auto& m : models)
      for (const auto& c : m.result.channels)
        std::printf("%-8s %-14s %5d %5d %10.2f %10.2f  %s\n",
                    (m.name == c.name ? m.name : m.name + "/" + c.name).c_str(), m.file.c_str(), m.result.oe.order,
                    m.result.oe.delay, c.fit_estimation_pct, c.fit_validation_pct,
                    ident::dynamics_text(m.result.model).c_str());
    for (const auto& m : models) {
      if (m.result.candidates.size() < 2) continue;
      std::printf("%s: chosen %s\n%s", m.name.c_str(), choice_text(m.result).c_str(),
                  candidates_table(m.result).c_str());
    }
    const NamedModel& shared = models.back();
    std::printf("%s: G = %s, H = %s, C = %s (%s)\n", shared.file.c_str(), matrix_text(shared.result.model.G).c_str(),
                column_text(shared.result.model.H).c_str(), column_text(shared.result.model.C).c_str(),
                shared.result.basis.c_str());
    for (const auto& r : reference_scores)
      std::printf("reference model %s on %s: fit est %.2f %%, val %.2f %%, rms error %.4g rad/s\n",
                  req.reference_model.c_str(), r.name.c_str(), r.fit_estimation_pct, r.fit_validation_pct, r.rms_radps);
    std::string delays;
    for (const auto& m : models)
      if (m.result.oe.delay > 0)
        delays += (delays.empty() ? "" : ", ") + m.file + " " + std::to_string(m.result.oe.delay) + " tick(s)";
    if (!delays.empty())
      std::printf("note: input delay found and left out of the model files (docs/identification.md): %s\n",
                  delays.c_str());
    std::printf("results in %s\n", out.c_str());
  }
  // What the data do not support: on stderr, also with --quiet.
  for (const auto& m : models)
    for (const auto& d : m.result.doubts) std::fprintf(stderr, "warning: %s: %s\n", m.file.c_str(), d.text.c_str());
  if (req.plot) {
    const int rc = run_process({kDebianPython, installed_file("scripts/plot_identification.py"), out});
    if (rc != 0) std::cerr << "trackbench identify: the models are written; plotting failed (exit " << rc << ")\n";
  }
  return 0;
}

}  // namespace trackbench
