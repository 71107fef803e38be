#include "sim/metrics.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

namespace trackbench {

namespace {
// Tick times are k * period: a bound given in seconds is met to within a nanosecond.
constexpr double kTimeTolerance_s = 1e-9;
double nan() { return std::numeric_limits<double>::quiet_NaN(); }
double rms(double sum_sq, std::int64_t n) { return n > 0 ? std::sqrt(sum_sq / static_cast<double>(n)) : nan(); }
double max_or_nan(double max, std::int64_t n) { return n > 0 ? max : nan(); }
}  // namespace

MetricOptions metric_options(const Scenario& scenario) {
  MetricOptions o;
  o.window_start_s = scenario.metrics.window_start_s;
  o.window_end_s =
      scenario.metrics.window_end_s > 0.0 ? scenario.metrics.window_end_s : std::numeric_limits<double>::infinity();
  o.settle_threshold_m = scenario.metrics.settle_threshold_m;
  o.settle_hold_s = scenario.metrics.settle_hold_s;
  o.goal_tolerance_m = scenario.metrics.goal_tolerance_m;
  if (scenario.push.duration_s > 0.0) o.push_end_s = scenario.push.start_s + scenario.push.duration_s;
  return o;
}

void MetricsAccumulator::add(const TickRecord& r) {
  if (r.has_pose) {
    // Cross- and along-track: the closest point of the path, searched near the last tick's (the
    // first tick starts from the reference's own time).
    if (path_) {
      tau_ = path_->closest_time(r.pose.x, r.pose.y, std::isnan(tau_) ? r.t : tau_);
      const ReferenceSample c = path_->sample(tau_);
      cross_ = std::hypot(r.pose.x - c.pose.x, r.pose.y - c.pose.y);
      along_ = path_->arc_length(tau_, r.t);  // > 0: the reference is ahead, the robot lags
      ++n_path_;
      max_cross_ = std::max(max_cross_, cross_);
      sum_sq_cross_ += cross_ * cross_;
      max_along_ = std::max(max_along_, std::abs(along_));
      sum_sq_along_ += along_ * along_;
    }
    if (r.t >= options_.window_start_s - kTimeTolerance_s && r.t <= options_.window_end_s + kTimeTolerance_s) {
      ++n_window_;
      w_max_norm_ = std::max(w_max_norm_, r.error.norm);
      w_sum_sq_norm_ += r.error.norm * r.error.norm;
      if (path_) {
        ++n_window_path_;
        w_max_cross_ = std::max(w_max_cross_, cross_);
        w_sum_sq_cross_ += cross_ * cross_;
        w_max_along_ = std::max(w_max_along_, std::abs(along_));
        w_sum_sq_along_ += along_ * along_;
      }
    }
    const bool in_band = r.error.norm <= options_.settle_threshold_m;
    if (!in_band) {
      in_band_since_ = nan();
    } else if (std::isnan(in_band_since_)) {
      in_band_since_ = r.t;
    }
    if (r.t >= options_.push_end_s - kTimeTolerance_s) {  // false while push_end_s is NaN
      if (std::isnan(first_after_push_t_)) first_after_push_t_ = r.t;
      if (!in_band) {
        in_band_after_push_since_ = nan();
      } else if (std::isnan(in_band_after_push_since_)) {
        in_band_after_push_since_ = r.t;
      }
    }
    if (path_ && std::isfinite(path_->end_time_s())) {
      const Pose2 end = path_->sample(path_->end_time_s()).pose;
      goal_distance_ = std::hypot(r.pose.x - end.x, r.pose.y - end.y);
      if (goal_distance_ > options_.goal_tolerance_m) {
        at_goal_since_ = nan();
      } else if (std::isnan(at_goal_since_)) {
        at_goal_since_ = r.t;
      }
    }
    if (!std::isnan(last_x_)) last_speed_ = std::hypot(r.pose.x - last_x_, r.pose.y - last_y_) / period_s_;
    last_x_ = r.pose.x;
    last_y_ = r.pose.y;
    last_t_ = r.t;
  }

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
  // A stretch in the band counts when it lasts to the end of the run (the last tick's end) and
  // for at least the hold; else the run has not settled (NaN).
  const double run_end = last_t_ + period_s_;
  const auto settled_since = [&](double since) {
    return !std::isnan(since) && run_end - since >= options_.settle_hold_s - kTimeTolerance_s ? since : nan();
  };
  // From the push's end: 0 when the robot is in the band from the first tick after it.
  double recovery = settled_since(in_band_after_push_since_);
  if (!std::isnan(recovery))
    recovery = in_band_after_push_since_ == first_after_push_t_ ? 0.0 : recovery - options_.push_end_s;
  // A route is complete once its reference has stopped at the end, the robot is within the goal
  // tolerance of the end and has been since (to the last tick), and it stands still (under 1 cm/s
  // over the last tick). NaN for the paths that have no end.
  const double route_end = path_ && std::isfinite(path_->end_time_s()) ? path_->end_time_s() : nan();
  double route_complete = nan();
  if (!std::isnan(route_end))
    route_complete = run_end >= route_end - kTimeTolerance_s && !std::isnan(at_goal_since_) && last_speed_ < 0.01 ? 1.0 : 0.0;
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
      {"max_cross_track_m", path_ ? max_or_nan(max_cross_, n_path_) : nan()},
      {"rms_cross_track_m", path_ ? rms(sum_sq_cross_, n_path_) : nan()},
      {"max_abs_along_track_m", path_ ? max_or_nan(max_along_, n_path_) : nan()},
      {"rms_along_track_m", path_ ? rms(sum_sq_along_, n_path_) : nan()},
      {"window_max_error_norm_m", max_or_nan(w_max_norm_, n_window_)},
      {"window_rms_error_m", rms(w_sum_sq_norm_, n_window_)},
      {"window_max_cross_track_m", max_or_nan(w_max_cross_, n_window_path_)},
      {"window_rms_cross_track_m", rms(w_sum_sq_cross_, n_window_path_)},
      {"window_max_abs_along_track_m", max_or_nan(w_max_along_, n_window_path_)},
      {"window_rms_along_track_m", rms(w_sum_sq_along_, n_window_path_)},
      {"settling_time_s", settled_since(in_band_since_)},
      {"recovery_time_s", recovery},
      {"route_end_s", route_end},
      {"goal_distance_m", goal_distance_},
      {"goal_reached_s", at_goal_since_},
      {"route_complete", route_complete},
  };
}

std::string number_to_text(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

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
