// Tracking metrics, accumulated tick by tick from TickRecords (never from the log file, so they
// are the same whether or not trajectory.csv is written). Names and meanings in docs/metrics.md.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "sim/simulation.h"

namespace trackbench {

// Ordered (name, value) pairs: metrics.json and comparison.csv keep this order.
using MetricList = std::vector<std::pair<std::string, double>>;

class MetricsAccumulator {
 public:
  // size_m: the base of the *_pct metrics (the circle's radius); period_s: the tick length.
  MetricsAccumulator(double size_m, double period_s) : size_m_(size_m), period_s_(period_s) {}
  void add(const TickRecord& r);
  // The tracking metrics over every tick added so far.
  MetricList tracking() const;

 private:
  double size_m_, period_s_;
  std::int64_t n_ = 0;
  double max_norm_ = 0, sum_sq_norm_ = 0, max_ex_ = 0, max_ey_ = 0;
  double max_heading_ = 0, sum_sq_heading_ = 0;
  double effort_ = 0, speed_limited_s_ = 0, torque_limited_s_ = 0;
};

// Writes {"key": value, ...} with shortest round-trip numbers (null for NaN); strings first.
std::string metrics_json(const std::vector<std::pair<std::string, std::string>>& strings, const MetricList& numbers);

// Shortest text that reads back to the same double ("0.1", "1e-05", "-3").
std::string number_to_text(double v);

}  // namespace trackbench
