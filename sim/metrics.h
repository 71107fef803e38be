// Tracking metrics, accumulated tick by tick from TickRecords (never from the log file, so they
// are the same whether or not trajectory.csv is written). Names and meanings in docs/metrics.md.
#pragma once

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "sim/simulation.h"

namespace trackbench {

// Ordered (name, value) pairs: metrics.json and comparison.csv keep this order.
using MetricList = std::vector<std::pair<std::string, double>>;

// What the window_*, settling and recovery metrics measure (the scenario's `metrics:` section).
struct MetricOptions {
  double window_start_s = 0.0;  // the window holds the ticks with start <= t <= end
  double window_end_s = std::numeric_limits<double>::infinity();
  double settle_threshold_m = 0.05;  // the band: error norm <= threshold
  double settle_hold_s = 1.0;        // the least time in the band, to the end of the run, that counts
  double goal_tolerance_m = 0.05;    // a route's end is reached within this distance
  double push_end_s = std::numeric_limits<double>::quiet_NaN();  // NaN: no push, no recovery time
};
// The options of a loaded scenario: its metrics: section and the end of its disturbance push.
MetricOptions metric_options(const Scenario& scenario);

class MetricsAccumulator {
 public:
  // size_m: the base of the *_pct metrics (the circle's radius); period_s: the tick length;
  // path: the reference, for the cross- and along-track metrics (NaN without one). The metrics'
  // names do not depend on the arguments (the experiment engine reads them from a default one).
  MetricsAccumulator(double size_m, double period_s, const Trajectory* path = nullptr, MetricOptions options = {})
      : size_m_(size_m), period_s_(period_s), path_(path), options_(options) {}
  void add(const TickRecord& r);
  // The tracking metrics over every tick added so far.
  MetricList tracking() const;

  // The last tick's distance to the path [m] and lag along it [m] (NaN before a tick with a pose).
  double cross_track_m() const { return cross_; }
  double along_track_m() const { return along_; }

 private:
  double size_m_, period_s_;
  const Trajectory* path_;
  MetricOptions options_;
  std::int64_t n_ = 0;
  double max_norm_ = 0, sum_sq_norm_ = 0, max_ex_ = 0, max_ey_ = 0;
  double max_heading_ = 0, sum_sq_heading_ = 0;
  double effort_ = 0, speed_limited_s_ = 0, torque_limited_s_ = 0;

  // Along the path: tau is the time the reference passes the robot's closest point (the next
  // tick's search starts there).
  double tau_ = std::numeric_limits<double>::quiet_NaN();
  double cross_ = std::numeric_limits<double>::quiet_NaN(), along_ = std::numeric_limits<double>::quiet_NaN();
  std::int64_t n_path_ = 0;
  double max_cross_ = 0, sum_sq_cross_ = 0, max_along_ = 0, sum_sq_along_ = 0;
  // In the window.
  std::int64_t n_window_ = 0, n_window_path_ = 0;
  double w_max_norm_ = 0, w_sum_sq_norm_ = 0, w_max_cross_ = 0, w_sum_sq_cross_ = 0, w_max_along_ = 0,
         w_sum_sq_along_ = 0;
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
