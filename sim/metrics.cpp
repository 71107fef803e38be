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

void MetricsAccumulator::ErrorStats::add(const TrackingError& e, bool on_path, double cross, double along) {
  ++n;
  max_norm = std::max(max_norm, e.norm);
  sum_sq_norm += e.norm * e.norm;
  max_ex = std::max(max_ex, std::abs(e.ex));
  max_ey = std::max(max_ey, std::abs(e.ey));
  max_heading = std::max(max_heading, std::abs(e.heading));
  sum_sq_heading += e.heading * e.heading;
  if (!on_path) return;
  ++n_path;
  max_cross = std::max(max_cross, cross);
  sum_sq_cross += cross * cross;
  max_along = std::max(max_along, std::abs(along));
  sum_sq_along += along * along;
}

void MetricsAccumulator::ErrorStats::append(MetricList& out, const std::string& prefix, double size_m,
                                            bool has_path) const {
  const double max_ex_m = max_or_nan(max_ex, n), max_ey_m = max_or_nan(max_ey, n);
  const std::int64_t np = has_path ? n_path : 0;
  out.insert(out.end(), {
                            {prefix + "max_error_norm_m", max_or_nan(max_norm, n)},
                            {prefix + "rms_error_m", rms(sum_sq_norm, n)},
                            {prefix + "max_abs_ex_m", max_ex_m},
                            {prefix + "max_abs_ey_m", max_ey_m},
                            {prefix + "max_abs_ex_pct", 100.0 * max_ex_m / size_m},
                            {prefix + "max_abs_ey_pct", 100.0 * max_ey_m / size_m},
                            {prefix + "axis_max_norm_m", std::hypot(max_ex_m, max_ey_m)},
                            {prefix + "max_heading_error_rad", max_or_nan(max_heading, n)},
                            {prefix + "rms_heading_error_rad", rms(sum_sq_heading, n)},
                            {prefix + "max_cross_track_m", max_or_nan(max_cross, np)},
                            {prefix + "rms_cross_track_m", rms(sum_sq_cross, np)},
                            {prefix + "max_abs_along_track_m", max_or_nan(max_along, np)},
                            {prefix + "rms_along_track_m", rms(sum_sq_along, np)},
                        });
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
    }
    run_.add(r.error, path_ != nullptr, cross_, along_);
    if (r.t >= options_.window_start_s - kTimeTolerance_s && r.t <= options_.window_end_s + kTimeTolerance_s)
      window_.add(r.error, path_ != nullptr, cross_, along_);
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
  }
  ++n_;
  last_t_ = r.t;
  effort_ += (r.u.left * r.u.left + r.u.right * r.u.right) * period_s_;
  if (r.speed_limited) speed_limited_s_ += period_s_;
  if (r.torque_limited) torque_limited_s_ += period_s_;
}

MetricList MetricsAccumulator::tracking() const {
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
  if (!std::isnan(route_end) && n_ > 0)
    route_complete = run_end >= route_end - kTimeTolerance_s && !std::isnan(at_goal_since_) && last_speed_ < 0.01 ? 1.0 : 0.0;
  const auto over_ticks = [&](double v) { return n_ > 0 ? v : nan(); };  // a run with no tick has no effort
  MetricList out;
  window_.append(out, "", size_m_, path_ != nullptr);
  out.insert(out.end(), {
                            {"control_effort", over_ticks(effort_)},
                            {"time_at_speed_limit_s", over_ticks(speed_limited_s_)},
                            {"time_at_torque_limit_s", over_ticks(torque_limited_s_)},
                        });
  run_.append(out, "run_", size_m_, path_ != nullptr);
  out.insert(out.end(), {
                            {"window_start_s", options_.window_start_s},
                            {"window_end_s", std::isfinite(options_.window_end_s) ? options_.window_end_s
                                                                                  : (n_ > 0 ? run_end : nan())},
                            {"settling_time_s", settled_since(in_band_since_)},
                            {"recovery_time_s", recovery},
                            {"route_end_s", route_end},
                            {"goal_distance_m", goal_distance_},
                            {"goal_reached_s", at_goal_since_},
                            {"route_complete", route_complete},
                        });
  return out;
}

void TrackMeter::add(const TickRecord& r) {
  const bool in_window =
      r.t >= options_.window_start_s - kTimeTolerance_s && r.t <= options_.window_end_s + kTimeTolerance_s;
  if (!r.has_pose || !in_window) {
    has_last_ = false;
    return;
  }
  const double difference = r.wheels.right - r.wheels.left;
  if (has_last_) {
    const double a = radius_m_ * period_s_ * (difference + last_difference_) / 2.0;
    const double b = std::remainder(r.pose.theta - last_theta_, 2.0 * M_PI);
    sum_aa_ += a * a;
    sum_ab_ += a * b;
    turned_ += std::abs(b);
  }
  has_last_ = true;
  last_theta_ = r.pose.theta;
  last_difference_ = difference;
}

MetricList TrackMeter::metrics() const {
  return {{"effective_track_m", turned_ >= 1.0 && sum_ab_ > 0.0 ? sum_aa_ / sum_ab_ : nan()}};
}

namespace {
constexpr double kStepBinsPerDecade = 1000.0;
constexpr double kStepLowestS = 1e-8;
constexpr int kStepBins = 11000;  // 1e-8 s to 1e3 s
}  // namespace

StepTimeMeter::StepTimeMeter(double period_s) : period_s_(period_s), bins_(kStepBins, 0) {}

void StepTimeMeter::add(double step_time_s) {
  const double t = std::isfinite(step_time_s) ? std::max(step_time_s, 0.0) : 0.0;
  ++count_;
  if (t > period_s_) ++misses_;
  max_s_ = std::max(max_s_, t);
  // Bin i holds (edge(i - 1), edge(i)], edge(i) = 1e-8 * 10^((i + 1) / 1000); the first takes
  // everything up to its edge, the last everything above.
  const double position = t > kStepLowestS ? std::ceil(std::log10(t / kStepLowestS) * kStepBinsPerDecade) - 1.0 : 0.0;
  const int bin = static_cast<int>(std::clamp(position, 0.0, static_cast<double>(kStepBins - 1)));
  ++bins_[static_cast<std::size_t>(bin)];
}

double StepTimeMeter::quantile(double q) const {
  if (count_ == 0) return std::numeric_limits<double>::quiet_NaN();
  const auto rank = static_cast<std::int64_t>(std::ceil(q * static_cast<double>(count_)));
  std::int64_t seen = 0;
  for (int i = 0; i < kStepBins; ++i) {
    seen += bins_[static_cast<std::size_t>(i)];
    if (seen >= rank) return std::min(max_s_, kStepLowestS * std::pow(10.0, (i + 1) / kStepBinsPerDecade));
  }
  return max_s_;
}

MetricList StepTimeMeter::metrics() const {
  return {{"step_time_p50_s", quantile(0.50)},
          {"step_time_p99_s", quantile(0.99)},
          {"step_time_max_s", count_ > 0 ? max_s_ : std::numeric_limits<double>::quiet_NaN()},
          {"step_deadline_misses", static_cast<double>(misses_)}};
}

namespace {

// The tracking figures, over the window (prefix "") or the whole run (prefix "run_").
void add_error_rows(std::vector<MetricInfo>& t, const std::string& prefix) {
  using K = MetricInfo::Kind;
  const bool run = !prefix.empty();
  const std::string window = run ? "run" : "tracking";
  const std::string over = run ? " over every tick of the run (the approach from the start pose included)"
                               : " over the tracking window";
  const auto row = [&](const std::string& name, const std::string& unit, double min_effect, const std::string& what) {
    t.push_back({prefix + name, unit, window, K::kLowerBetter, min_effect, what + over});
  };
  row("max_error_norm_m", "m", 1e-3, "maximum of e_norm (the position error's length)");
  row("rms_error_m", "m", 1e-3, "root mean square of e_norm");
  row("max_abs_ex_m", "m", 1e-3, "maximum of abs(ex) (world x)");
  row("max_abs_ey_m", "m", 1e-3, "maximum of abs(ey) (world y)");
  row("max_abs_ex_pct", "%", 0.1, "max_abs_ex_m relative to the trajectory's size (a circle's radius),");
  row("max_abs_ey_pct", "%", 0.1, "max_abs_ey_m relative to the trajectory's size,");
  row("axis_max_norm_m", "m", 1e-3,
      "hypot(max_abs_ex_m, max_abs_ey_m), how the paper's Table I \"max norm of error vector\" reads "
      "(>= max_error_norm_m),");
  row("max_heading_error_rad", "rad", 0.01, "maximum of abs(e_heading)");
  row("rms_heading_error_rad", "rad", 0.01, "root mean square of e_heading");
  row("max_cross_track_m", "m", 1e-3,
      "maximum of the cross-track error (the distance to the closest point of the reference's path, "
      "whatever the time; null without a path)");
  row("rms_cross_track_m", "m", 1e-3, "root mean square of the cross-track error");
  row("max_abs_along_track_m", "m", 1e-3,
      "maximum of abs(along-track error) (the arc length from that closest point to the reference point, "
      "> 0 when the robot lags)");
  row("rms_along_track_m", "m", 1e-3, "root mean square of the along-track error");
}

std::vector<MetricInfo> build_metric_table() {
  using K = MetricInfo::Kind;
  std::vector<MetricInfo> t;
  add_error_rows(t, "");
  t.push_back({"control_effort", "(rad/s)^2 s", "run", K::kLowerBetter, 1.0,
               "sum over ticks of (ul^2 + ur^2) * period: the motor inputs' energy"});
  t.push_back({"time_at_speed_limit_s", "s", "run", K::kLowerBetter, 0.1,
               "time with a desired wheel speed clamped to control.max_wheel_speed_radps"});
  t.push_back({"time_at_torque_limit_s", "s", "run", K::kLowerBetter, 0.1,
               "time with a wheel motor at its torque limit in some physics substep"});
  add_error_rows(t, "run_");
  t.push_back({"window_start_s", "s", "", K::kDescribed, nan(),
               "where the tracking window starts: metrics.window_start_s, by default a quarter of duration_s"});
  t.push_back({"window_end_s", "s", "", K::kDescribed, nan(),
               "where it ends: metrics.window_end_s, by default the end of the run"});
  t.push_back({"settling_time_s", "s", "run", K::kCensored, 1.0,
               "the time of the first tick after which e_norm stays <= metrics.settle_threshold_m to the end of the "
               "run, for at least metrics.settle_hold_s; 0 if it never left the band; null if it never settled"});
  t.push_back({"recovery_time_s", "s", "run", K::kCensored, 1.0,
               "the same counted from the end of the disturbance push, over the ticks from then on: 0 if e_norm is "
               "in the band from the first tick after the push; null without a push or when the run never got back "
               "in the band for the hold"});
  t.push_back({"route_end_s", "s", "", K::kDescribed, nan(),
               "when a route's reference arrives at its end and stops; null for the paths that have no end"});
  t.push_back({"goal_distance_m", "m", "end", K::kLowerBetter, 1e-3,
               "distance from the robot to the route's end point at the last tick; null without a route"});
  t.push_back({"goal_reached_s", "s", "run", K::kCensored, 1.0,
               "the time of the first tick from which the robot stays within metrics.goal_tolerance_m of the "
               "route's end to the end of the run; null if it is not there at the end"});
  t.push_back({"route_complete", "", "end", K::kHigherBetter, nan(),
               "1 when the route is done (the run lasted past route_end_s, goal_reached_s is not null and the robot "
               "moved less than 1 cm/s over the last tick), 0 when not; null without a route"});
  t.push_back({"final_x_m", "m", "end", K::kDescribed, nan(), "x of the pose after the last tick"});
  t.push_back({"final_y_m", "m", "end", K::kDescribed, nan(), "y of the pose after the last tick"});
  t.push_back({"final_theta_rad", "rad", "end", K::kDescribed, nan(), "heading after the last tick, in (-pi, pi]"});
  t.push_back({"sim_time_s", "s", "", K::kDescribed, nan(), "simulated time"});
  t.push_back({"wall_time_s", "s", "", K::kDescribed, nan(),
               "wall-clock time of the loop: not deterministic (left out of trials.csv)"});
  t.push_back({"real_time_factor", "", "", K::kDescribed, nan(),
               "sim_time_s / wall_time_s: not deterministic (left out of trials.csv)"});
  t.push_back({"control_ticks", "", "", K::kDescribed, nan(), "control ticks run"});
  t.push_back({"physics_steps", "", "", K::kDescribed, nan(), "Bullet steps run (0 on the kinematic plant)"});
  t.push_back({"step_time_p50_s", "s", "run", K::kDescribed, nan(),
               "median wall-clock time of the controller's step (nearest rank, from a histogram of 1000 log bins per "
               "decade: at most 0.24 % high; a plugin's or Python controller's includes the guard's thread hand-off): "
               "not deterministic (left out of trials.csv)"});
  t.push_back({"step_time_p99_s", "s", "run", K::kDescribed, nan(),
               "the 99th percentile of the same (nearest rank): not deterministic"});
  t.push_back({"step_time_max_s", "s", "run", K::kDescribed, nan(), "the longest step: not deterministic"});
  t.push_back({"step_deadline_misses", "", "run", K::kDescribed, nan(),
               "steps that took longer than control.period_s (on the board their command would miss its period): "
               "not deterministic"});
  t.push_back({"chassis_rise_max_m", "m", "run", K::kDescribed, nan(),
               "only when ground: has a slope or boxes (Bullet plant): the most the axle midpoint's frame rose above "
               "its height over the ground's plane at t = 0, along the plane's normal, sampled after every tick"});
  t.push_back({"chassis_rise_min_m", "m", "run", K::kDescribed, nan(),
               "the same runs: the most it fell below that height (a negative number)"});
  t.push_back({"chassis_pitch_max_rad", "rad", "run", K::kDescribed, nan(),
               "the same runs: the largest tilt of the base frame's x (nose) axis out of the ground's plane"});
  t.push_back({"chassis_roll_max_rad", "rad", "run", K::kDescribed, nan(),
               "the same runs: the largest tilt of the base frame's y (left side) axis out of the ground's plane"});
  t.push_back({"effective_track_m", "m", "tracking", K::kDescribed, nan(),
               "only for a skid steer: the track B that makes the kinematics' turn rate, r (wr - wl) / B, fit the "
               "robot's best (least squares over the ticks of the tracking window, r the nominal wheel radius); "
               "null unless the robot turned at least 1 rad in the window. Measured on an open-loop spin, it is "
               "robot.effective_track_m (scenarios/skid_steer/measure_track.yaml, docs/physics.md)"});
  t.push_back({"frames_written", "", "", K::kDescribed, nan(), "PNG frames written (runs with render.enabled)"});
  t.push_back({"hil_*", "", "run", K::kDescribed, nan(),
               "link statistics of a hardware-in-the-loop run: packets, loss, malformed datagrams, sequence "
               "anomalies, RTT and jitter, deadline misses, faults, time to safe stop (docs/hil-protocol.md)"});
  return t;
}

}  // namespace

const std::vector<MetricInfo>& metric_table() {
  static const std::vector<MetricInfo> table = build_metric_table();
  return table;
}

const MetricInfo* find_metric_info(const std::string& name) {
  for (const auto& m : metric_table()) {
    if (m.name == name) return &m;
    if (!m.name.empty() && m.name.back() == '*' && name.compare(0, m.name.size() - 1, m.name, 0, m.name.size() - 1) == 0)
      return &m;
  }
  return nullptr;
}

std::string to_string(MetricInfo::Kind kind) {
  switch (kind) {
    case MetricInfo::Kind::kLowerBetter: return "lower is better";
    case MetricInfo::Kind::kCensored: return "lower is better, censored";
    case MetricInfo::Kind::kHigherBetter: return "1 is better";
    case MetricInfo::Kind::kDescribed: return "described";
  }
  return "";
}

std::string metric_table_markdown() {
  std::string md =
      "| metric | unit | over | compared | smallest difference that matters | definition |\n"
      "|---|---|---|---|---|---|\n";
  for (const auto& m : metric_table()) {
    const std::string over = m.window == "tracking" ? "tracking window"
                             : m.window == "run"    ? "whole run"
                             : m.window == "end"    ? "last tick"
                                                    : "";
    const std::string effect = std::isnan(m.min_effect) ? "" : number_to_text(m.min_effect) + (m.unit.empty() ? "" : " " + m.unit);
    md += "| " + m.name + " | " + m.unit + " | " + over + " | " + to_string(m.kind) + " | " + effect + " | " +
          m.definition + " |\n";
  }
  return md;
}

std::string number_to_text(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  // A whole number (a count of ticks or steps) as an integer: the shortest form would write
  // 100000 as 1e+05. Below 2^53 every such double is an exact integer.
  const bool whole = v == std::trunc(v) && std::abs(v) < 9007199254740992.0;
  const auto res = whole ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed)
                         : std::to_chars(buf, buf + sizeof buf, v);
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
