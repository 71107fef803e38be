#include "sim/metrics.h"

#include <charconv>
#include <cmath>

namespace trackbench {

void MetricsAccumulator::add(const TickRecord& r) {
  ++n_;
  max_norm_ = std::max(max_norm_, r.error.norm);
  sum_sq_norm_ += r.error.norm * r.error.norm;
  max_ex_ = std::max(max_ex_, std::abs(r.error.ex));
  max_ey_ = std::max(max_ey_, std::abs(r.error.ey));
  max_heading_ = std::max(max_heading_, std::abs(r.error.heading));
  sum_sq_heading_ += r.error.heading * r.error.heading;
  effort_ += (r.u.left * r.u.left + r.u.right * r.u.right) * period_s_;
  if (r.speed_limited) speed_limited_s_ += period_s_;
  if (r.torque_limited) torque_limited_s_ += period_s_;
}

MetricList MetricsAccumulator::tracking() const {
  const double n = n_ > 0 ? static_cast<double>(n_) : 1.0;
  return {
      {"max_error_norm_m", max_norm_},
      {"rms_error_m", std::sqrt(sum_sq_norm_ / n)},
      {"max_abs_ex_m", max_ex_},
      {"max_abs_ey_m", max_ey_},
      {"max_abs_ex_pct", 100.0 * max_ex_ / size_m_},
      {"max_abs_ey_pct", 100.0 * max_ey_ / size_m_},
      // The norm of the two per-axis maxima: how the paper's Table I first column reads.
      {"axis_max_norm_m", std::hypot(max_ex_, max_ey_)},
      {"max_heading_error_rad", max_heading_},
      {"rms_heading_error_rad", std::sqrt(sum_sq_heading_ / n)},
      {"control_effort", effort_},
      {"time_at_speed_limit_s", speed_limited_s_},
      {"time_at_torque_limit_s", torque_limited_s_},
  };
}

std::string number_to_text(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

namespace {
std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char esc[8];
          std::snprintf(esc, sizeof esc, "\\u%04x", c);
          out += esc;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}
}  // namespace

std::string metrics_json(const std::vector<std::pair<std::string, std::string>>& strings, const MetricList& numbers) {
  std::string out = "{\n";
  bool first = true;
  for (const auto& [k, v] : strings) {
    out += std::string(first ? "" : ",\n") + "  " + json_string(k) + ": " + json_string(v);
    first = false;
  }
  for (const auto& [k, v] : numbers) {
    out += std::string(first ? "" : ",\n") + "  " + json_string(k) + ": " + number_to_text(v);
    first = false;
  }
  return out + "\n}\n";
}

}  // namespace trackbench
