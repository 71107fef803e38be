#include "apps/identify_command.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "apps/plot_command.h"
#include "core/error.h"
#include "identification/csv_log.h"
#include "identification/identify.h"
#include "sim/metrics.h"
#include "sim/run.h"
#include "sim/scenario.h"

namespace fs = std::filesystem;

namespace trackbench {

namespace {

struct NamedModel {
  std::string name;  // "left", "right", "motor" (all channels)
  std::string file;  // motor_left.yaml, motor.yaml
  std::vector<std::string> channels;
  ident::Identified result;
};

// Shortest round-trip text; not-a-number and infinities by name (number_to_text writes JSON's null).
std::string text(double v) { return std::isfinite(v) ? number_to_text(v) : std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf"; }

std::string matrix_text(const Eigen::MatrixXd& m) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    s += i ? ", [" : "[";
    for (Eigen::Index j = 0; j < m.cols(); ++j) s += (j ? ", " : "") + text(m(i, j));
    s += "]";
  }
  return s + "]";
}
std::string column_text(const Eigen::MatrixXd& m) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < m.size(); ++i) s += (i ? ", " : "") + text(m(i));
  return s + "]";
}
std::string list_text(const std::vector<double>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + text(v[i]);
  return s + "]";
}
std::string complex_list_json(const Eigen::VectorXcd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i)
    s += (i ? ", [" : "[") + text(v(i).real()) + ", " + text(v(i).imag()) + "]";
  return s + "]";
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
  o << "; order " << r.oe.order << ", structure " << req.structure << "; output-error fit on validation data:";
  for (const auto& c : r.channels) o << " " << c.name << " " << fixed(c.fit_validation_pct, 2) << " %";
  o << "\n# poles |z| " << fixed(r.summary.poles_z.cwiseAbs().maxCoeff(), 4) << ", wn " << fixed(r.summary.wn_radps, 3)
    << " rad/s, zeta " << fixed(r.summary.zeta, 4) << ", DC gain " << fixed(r.summary.dc_gain, 4) << "\n"
    << "# basis: " << r.basis << "\n";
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
  o << "],\n      \"order\": " << r.oe.order << ",\n      \"delay_ticks\": " << r.oe.delay
    << ",\n      \"G\": " << matrix_text(r.model.G) << ",\n      \"H\": " << column_text(r.model.H)
    << ",\n      \"C\": " << column_text(r.model.C) << ",\n      \"D\": 0"
    << ",\n      \"basis\": " << json_string(r.basis) << ",\n      \"structure\": " << json_string(structure)
    << ",\n      \"poles_z\": " << complex_list_json(r.summary.poles_z)
    << ",\n      \"poles_s\": " << complex_list_json(r.summary.poles_s)
    << ",\n      \"wn_radps\": " << text(r.summary.wn_radps) << ",\n      \"zeta\": " << text(r.summary.zeta)
    << ",\n      \"dc_gain\": " << text(r.summary.dc_gain) << ",\n      \"arx\": {\"a\": " << list_text(r.arx.a)
    << ", \"b\": " << list_text(r.arx.b) << ", \"cost\": " << text(r.cost_arx) << "}"
    << ",\n      \"output_error\": {\"a\": " << list_text(r.oe.a) << ", \"b\": " << list_text(r.oe.b)
    << ", \"cost\": " << text(r.cost_oe) << ", \"iterations\": " << r.iterations
    << ", \"converged\": " << (r.converged ? "true" : "false") << "}"
    << ",\n      \"fit\": {";
  for (size_t i = 0; i < r.channels.size(); ++i) {
    const auto& c = r.channels[i];
    o << (i ? ", " : "") << json_string(c.name) << ": {\"estimation_pct\": " << text(c.fit_estimation_pct)
      << ", \"validation_pct\": " << text(c.fit_validation_pct) << ", \"estimation_samples\": " << c.estimation_samples
      << ", \"validation_samples\": " << c.validation_samples << "}";
  }
  o << "}\n    }";
  return o.str();
}

std::string poles_text(const Eigen::VectorXcd& p) {
  std::string s;
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    if (p(i).imag() < -1e-12) continue;  // one of each conjugate pair
    if (!s.empty()) s += ", ";
    s += fixed(p(i).real(), 4);
    if (p(i).imag() > 1e-12) s += " +- " + fixed(p(i).imag(), 4) + "j";
  }
  return s;
}

}  // namespace

int run_identify(const IdentifyRequest& req) {
  // ---- everything checked before anything is written ----
  if (req.order < 1 || req.order > 3)
    throw ConfigError("--order " + std::to_string(req.order) + ": expected 1, 2 or 3");
  if (req.structure != "free" && req.structure != "second_order")
    throw ConfigError("--structure " + req.structure + ": expected free or second_order");
  if (req.structure == "second_order" && req.order != 2)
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
    cols = ident::read_csv_columns(req.log, names);
  } catch (const std::invalid_argument& e) {
    std::string what = e.what();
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
  opt.order = req.order;
  opt.structure = req.structure == "second_order" ? ident::IdentifyOptions::Structure::kSecondOrder
                                                  : ident::IdentifyOptions::Structure::kFree;
  opt.delay = delay;
  opt.estimation_fraction = req.estimation_fraction;
  opt.Ts_s = Ts;
  std::vector<NamedModel> models;
  const auto fit = [&](const std::string& name, const std::string& file, const std::vector<ident::Channel>& chans) {
    NamedModel m{name, file, {}, {}};
    for (const auto& c : chans) m.channels.push_back(c.name);
    try {
      m.result = ident::identify(chans, opt);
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
    j << "{\n  \"log\": " << json_string(fs::absolute(req.log).string()) << ",\n  \"Ts_s\": " << text(Ts)
      << ",\n  \"rows\": " << rows << ",\n  \"order\": " << req.order << ",\n  \"delay\": " << json_string(req.delay)
      << ",\n  \"estimation_fraction\": " << text(req.estimation_fraction) << ",\n  \"models\": [\n";
    for (size_t i = 0; i < models.size(); ++i) j << (i ? ",\n" : "") << model_json(models[i], req.structure);
    j << "\n  ]";
    if (!reference_scores.empty()) {
      j << ",\n  \"reference_model\": {\"file\": " << json_string(resolve_data_path(req.reference_model))
        << ", \"fit\": {";
      for (size_t i = 0; i < reference_scores.size(); ++i) {
        const auto& r = reference_scores[i];
        j << (i ? ", " : "") << json_string(r.name) << ": {\"estimation_pct\": " << text(r.fit_estimation_pct)
          << ", \"validation_pct\": " << text(r.fit_validation_pct) << ", \"rms_error_radps\": " << text(r.rms_radps)
          << "}";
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
    std::printf("identify %s: order %d, Ts = %s s, %zu samples per channel, estimation %zu / validation %zu\n",
                req.log.c_str(), req.order, text(Ts).c_str(), rows,
                models.front().result.channels.front().estimation_samples,
                models.front().result.channels.front().validation_samples);
    std::printf("%-8s %-14s %5s %10s %10s %-26s %10s %7s %8s\n", "model", "file", "delay", "fit est %", "fit val %",
                "poles (z)", "wn rad/s", "zeta", "DC gain");
    for (const auto& m : models)
      for (const auto& c : m.result.channels)
        std::printf("%-8s %-14s %5d %10.2f %10.2f %-26s %10.3f %7.4f %8.4f\n",
                    (m.name == c.name ? m.name : m.name + "/" + c.name).c_str(), m.file.c_str(), m.result.oe.delay,
                    c.fit_estimation_pct, c.fit_validation_pct, poles_text(m.result.summary.poles_z).c_str(),
                    m.result.summary.wn_radps, m.result.summary.zeta, m.result.summary.dc_gain);
    const NamedModel& shared = models.back();
    std::printf("%s: G = %s, H = %s, C = %s (%s)\n", shared.file.c_str(), matrix_text(shared.result.model.G).c_str(),
                column_text(shared.result.model.H).c_str(), column_text(shared.result.model.C).c_str(),
                shared.result.basis.c_str());
    for (const auto& r : reference_scores)
      std::printf("reference model %s on %s: fit est %.2f %%, val %.2f %%, rms error %.4g rad/s\n",
                  req.reference_model.c_str(), r.name.c_str(), r.fit_estimation_pct, r.fit_validation_pct, r.rms_radps);
    if (shared.result.oe.delay > 0)
      std::printf(
          "note: the log shows an input delay of %d tick(s); the model files leave it out "
          "(docs/identification.md)\n",
          shared.result.oe.delay);
    std::printf("results in %s\n", out.c_str());
  }
  if (req.plot) {
    const int rc =
        run_process({kDebianPython, (fs::path(data_dir()) / "scripts" / "plot_identification.py").string(), out});
    if (rc != 0) std::cerr << "trackbench identify: the models are written; plotting failed (exit " << rc << ")\n";
  }
  return 0;
}

}  // namespace trackbench
