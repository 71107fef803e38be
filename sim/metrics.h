// Tracking metrics, accumulated tick by tick from TickRecords (never from the log file, so they
// are the same whether or not trajectory.csv is written). Names and meanings: metric_table() below,
// docs/outputs.md.
#pragma once

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "sim/simulation.h"

namespace trackbench {

// Ordered (name, value) pairs: metrics.json and comparison.csv keep this order.
using MetricList = std::vector<std::pair<std::string, double>>;

// Where the tracking figures are measured (the scenario's `metrics:` section, docs/outputs.md).
struct MetricOptions {
  // The tracking window holds the ticks with start <= t <= end: the headline tracking figures
  // (max_error_norm_m, max_heading_error_rad, ...) are over it, their run_* twins over every tick.
  double window_start_s = 0.0;
  double window_end_s = std::numeric_limits<double>::infinity();
  double settle_threshold_m = 0.05;  // the band: error norm <= threshold
  double settle_hold_s = 1.0;        // the least time in the band, to the end of the run, that counts
  double goal_tolerance_m = 0.05;    // a route's end is reached within this distance
  double push_end_s = std::numeric_limits<double>::quiet_NaN();  // NaN: no push, no recovery time
};
// The options of a loaded scenario: its metrics: section and the end of its disturbance push.
MetricOptions metric_options(const Scenario& scenario);

// What a metric is, for the reader (docs/outputs.md is generated from this table: `trackbench
// metrics`) and for the experiment statistics (experiment.json carries it to
// scripts/experiment_stats.py): one declaration per metric, in metrics.json's order.
struct MetricInfo {
  enum class Kind {
    kLowerBetter,   // a score: errors, effort, time at a limit
    kCensored,      // the time until an event, lower is better; null = it had not happened by the end
    kHigherBetter,  // a yes (1) or no (0) outcome: route_complete
    kDescribed,     // describes a run (its final pose, its counts): summarised, never compared
  };
  std::string name;
  std::string unit;
  std::string window;  // "tracking" (the window), "run" (every tick), "end" (the last tick), "" (not over ticks)
  Kind kind = Kind::kDescribed;
  // The smallest difference that matters, in the metric's unit (NaN: not compared); an
  // experiment's `experiment.min_effect` overrides it per metric.
  double min_effect = std::numeric_limits<double>::quiet_NaN();
  std::string definition;
};
// Every metric a run can write, in order; the families (`hil_*`) as one row ending in '*'.
const std::vector<MetricInfo>& metric_table();
// The row of a metric name (a family's row for its members), or nullptr.
const MetricInfo* find_metric_info(const std::string& name);
std::string to_string(MetricInfo::Kind kind);
// The table as Markdown, as docs/outputs.md holds it.
std::string metric_table_markdown();

class MetricsAccumulator {
 public:
  // size_m: the base of the *_pct metrics (the circle's radius); period_s: the tick length;
  // path: the reference, for the cross- and along-track metrics (NaN without one). The metrics'
  // names do not depend on the arguments (the experiment engine reads them from a default one).
  MetricsAccumulator(double size_m, double period_s, const Trajectory* path = nullptr, MetricOptions options = {})
      : size_m_(size_m), period_s_(period_s), path_(path), options_(options) {}
  void add(const TickRecord& r);
  // The tracking metrics over the ticks added so far (null, never 0, where no tick counted).
  MetricList tracking() const;

  // The last tick's distance to the path [m] and lag along it [m] (NaN before a tick with a pose).
  double cross_track_m() const { return cross_; }
  double along_track_m() const { return along_; }

 private:
  // Maxima and sums of squares of the errors over a set of ticks (the window, or all of them).
  struct ErrorStats {
    std::int64_t n = 0, n_path = 0;
    double max_norm = 0, sum_sq_norm = 0, max_ex = 0, max_ey = 0, max_heading = 0, sum_sq_heading = 0;
    double max_cross = 0, sum_sq_cross = 0, max_along = 0, sum_sq_along = 0;
    void add(const TrackingError& e, bool on_path, double cross, double along);
    // `prefix` + the figures, in metric_table()'s order.
    void append(MetricList& out, const std::string& prefix, double size_m, bool has_path) const;
  };
  double size_m_, period_s_;
  const Trajectory* path_;
  MetricOptions options_;
  std::int64_t n_ = 0;
  ErrorStats run_, window_;
  double effort_ = 0, speed_limited_s_ = 0, torque_limited_s_ = 0;

  // Along the path: tau is the time the reference passes the robot's closest point (the next
  // tick's search starts there).
  double tau_ = std::numeric_limits<double>::quiet_NaN();
  double cross_ = std::numeric_limits<double>::quiet_NaN(), along_ = std::numeric_limits<double>::quiet_NaN();
  // Settling: the start of the current stretch in the band (NaN while out of it), over the whole
  // run and over the ticks from the push's end on.
  double last_t_ = std::numeric_limits<double>::quiet_NaN();
  double in_band_since_ = std::numeric_limits<double>::quiet_NaN();
  double first_after_push_t_ = std::numeric_limits<double>::quiet_NaN();
  double in_band_after_push_since_ = std::numeric_limits<double>::quiet_NaN();
  // A route's end: the distance to it at the last tick, since when the robot has been within the
  // goal tolerance (NaN while out of it), and the robot's speed over the last tick.
  double goal_distance_ = std::numeric_limits<double>::quiet_NaN();
  double at_goal_since_ = std::numeric_limits<double>::quiet_NaN();
  double last_x_ = std::numeric_limits<double>::quiet_NaN(), last_y_ = std::numeric_limits<double>::quiet_NaN();
  double last_speed_ = std::numeric_limits<double>::quiet_NaN();
};

// A skid steer's effective track, measured from a run (metric effective_track_m): the track B
// that makes the kinematics' turn, r (wr - wl) / B, best fit the robot's in least squares over
// the ticks of the tracking window. Over each tick, a = r times the trapezoid of the measured
// wr - wl (r: the wheel radius the controllers are given) and b = the heading's change (the true
// pose's, unwrapped); the fit of b = a / B is B = sum(a^2) / sum(a b). NaN unless the robot
// turned at least 1 rad in the window, all told, and sum(a b) > 0.
class TrackMeter {
 public:
  TrackMeter(double wheel_radius_m, double period_s, MetricOptions options)
      : radius_m_(wheel_radius_m), period_s_(period_s), options_(options) {}
  void add(const TickRecord& r);
  // {"effective_track_m", B}.
  MetricList metrics() const;

 private:
  double radius_m_, period_s_;
  MetricOptions options_;
  bool has_last_ = false;
  double last_theta_ = 0.0, last_difference_ = 0.0;
  double sum_aa_ = 0.0, sum_ab_ = 0.0, turned_ = 0.0;
};

// The controller's computation (TickRecord::step_time_s, wall clock): metrics step_time_p50_s,
// step_time_p99_s, step_time_max_s and step_deadline_misses (steps longer than the control
// period). The quantiles are nearest-rank (the smallest time at or above which fall at least
// 50 % or 99 % of the steps) read from a histogram of 1000 logarithmic bins per decade from 10 ns
// to 1000 s, as the bin's upper edge: at most 0.24 % above the exact order statistic, in fixed
// memory for any number of ticks. The maximum is exact. Not deterministic: never in trajectory.csv
// or an experiment's trials.csv.
class StepTimeMeter {
 public:
  explicit StepTimeMeter(double period_s);
  void add(double step_time_s);
  MetricList metrics() const;

 private:
  double quantile(double q) const;
  double period_s_;
  std::vector<std::int64_t> bins_;
  std::int64_t count_ = 0, misses_ = 0;
  double max_s_ = 0.0;
};

// Writes {"key": value, ...} with shortest round-trip numbers (null for NaN); strings first.
std::string metrics_json(const std::vector<std::pair<std::string, std::string>>& strings, const MetricList& numbers);

// `s` as a JSON string literal, quotes and control characters escaped.
std::string json_string(const std::string& s);
// A CSV text cell (RFC 4180): quoted, its quotes doubled, when it holds a comma, a quote or a
// line break; as it is otherwise.
std::string csv_field(const std::string& s);

// Shortest text that reads back to the same double ("0.1", "1e-05", "-3").
std::string number_to_text(double v);

}  // namespace trackbench
