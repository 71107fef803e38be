// The metrics users asked for (issue 9, section 3): cross- and along-track error, a time window,
// settling and recovery times. First on hand-made ticks with known answers, then on runs.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

#include "cli_helpers.h"
#include "sim/metrics.h"
#include "sim/scenario.h"
#include "sim/simulation.h"
#include "tests/support/test_paths.h"

namespace trackbench {
namespace {

using testing::fresh_dir;
using testing::read_text;
using testing::run_cli;

using trackbench::testing::kScenarios;
constexpr double kControlPeriod = 0.01;

double metric(const MetricList& list, const std::string& name) {
  for (const auto& [k, v] : list)
    if (k == name) return v;
  ADD_FAILURE() << "no metric " << name;
  return std::nan("");
}

// A tick at time t with the robot at (x, y) and the given error norm (the reference part is
// what the metrics do not read for the path: they project onto the trajectory themselves).
TickRecord tick_at(std::int64_t k, double x, double y, double norm) {
  TickRecord r;
  r.k = k;
  r.t = static_cast<double>(k) * kControlPeriod;
  r.pose = Pose2{x, y, 0.0};
  r.error.norm = norm;
  return r;
}

TEST(PathMetrics, ARobotOnACircleOfRadiusOnePointOneIsATenthOffTheUnitCircleAndNotLate) {
  // Unit circle, 200 s a lap; the robot rides radius 1.1 at the reference's own angle for 10 s:
  // every tick is 0.1 m from the path at the reference's own point, so max = rms = 0.1 m
  // across and 0 along.
  const auto circle = make_circle(CircleParams{});
  MetricsAccumulator m(1.0, kControlPeriod, circle.get());
  for (std::int64_t k = 0; k < 1000; ++k) {
    const double phi = 2.0 * M_PI * static_cast<double>(k) * kControlPeriod / 200.0;
    m.add(tick_at(k, 1.1 * std::cos(phi), 1.1 * std::sin(phi), 0.1));
  }
  const MetricList out = m.tracking();
  EXPECT_NEAR(metric(out, "max_cross_track_m"), 0.1, 1e-14);
  EXPECT_NEAR(metric(out, "rms_cross_track_m"), 0.1, 1e-14);
  EXPECT_NEAR(metric(out, "max_abs_along_track_m"), 0.0, 1e-12);
  EXPECT_NEAR(metric(out, "rms_along_track_m"), 0.0, 1e-12);
}

TEST(PathMetrics, ARobotOnTheCircleLaggingByAKnownAngleHasNoCrossTrackAndThatArcAlong) {
  // Unit circle; the robot on it 0.25 rad behind the reference at every tick: cross-track 0,
  // along-track R * 0.25 = 0.25 m, while the error norm is the chord 2 sin(0.125) = 0.2494 m.
  const auto circle = make_circle(CircleParams{});
  MetricsAccumulator m(1.0, kControlPeriod, circle.get());
  for (std::int64_t k = 0; k < 1000; ++k) {
    const double phi = 2.0 * M_PI * static_cast<double>(k) * kControlPeriod / 200.0 - 0.25;
    m.add(tick_at(k, std::cos(phi), std::sin(phi), 2.0 * std::sin(0.125)));
  }
  const MetricList out = m.tracking();
  EXPECT_NEAR(metric(out, "max_cross_track_m"), 0.0, 1e-14);
  EXPECT_NEAR(metric(out, "max_abs_along_track_m"), 0.25, 1e-13);
  EXPECT_NEAR(metric(out, "rms_along_track_m"), 0.25, 1e-13);
  EXPECT_NEAR(m.along_track_m(), 0.25, 1e-13);
}

// Error norm 0.3 exp(-t / 2) (a robot starting 0.3 m off and converging with a 2 s time constant).
void add_decay(MetricsAccumulator& m, std::int64_t ticks) {
  for (std::int64_t k = 0; k < ticks; ++k)
    m.add(tick_at(k, 0, 0, 0.3 * std::exp(-static_cast<double>(k) * kControlPeriod / 2.0)));
}

TEST(PathMetrics, SettlingTimeIsWhenTheErrorEntersTheBandForGood) {
  // 0.3 exp(-t / 2) <= 0.05 from t = 2 ln 6 = 3.5835 s: the first tick at or after it is 3.59 s.
  MetricsAccumulator m(1.0, kControlPeriod);
  add_decay(m, 1000);
  EXPECT_NEAR(metric(m.tracking(), "settling_time_s"), 3.59, 1e-12);
  EXPECT_TRUE(std::isnan(metric(m.tracking(), "recovery_time_s")));  // no push
}

TEST(PathMetrics, ARunThatEntersTheBandLessThanTheHoldBeforeItsEndHasNotSettled) {
  // The same decay for 4 s: in the band from 3.59 s, 0.41 s before the end, less than the 1 s hold.
  MetricsAccumulator m(1.0, kControlPeriod);
  add_decay(m, 400);
  EXPECT_TRUE(std::isnan(metric(m.tracking(), "settling_time_s")));
  // With a hold of 0.4 s it has.
  MetricOptions o;
  o.settle_hold_s = 0.4;
  MetricsAccumulator held(1.0, kControlPeriod, nullptr, o);
  add_decay(held, 400);
  EXPECT_NEAR(metric(held.tracking(), "settling_time_s"), 3.59, 1e-12);
}

TEST(PathMetrics, RecoveryTimeCountsFromThePushsEndAndLeavingTheBandAgainResetsSettling) {
  // In the band (0.01 m) except 0.2 m from 5.00 s to 6.49 s; the push ended at 5.3 s: back in the
  // band at 6.50 s, 6.50 - 5.3 = 1.2 s after the push's end; settled at 6.50 s too (not at 0).
  MetricOptions o;
  o.push_end_s = 5.3;
  MetricsAccumulator m(1.0, kControlPeriod, nullptr, o);
  for (std::int64_t k = 0; k < 1000; ++k) m.add(tick_at(k, 0, 0, k >= 500 && k < 650 ? 0.2 : 0.01));
  EXPECT_NEAR(metric(m.tracking(), "recovery_time_s"), 1.2, 1e-12);
  EXPECT_NEAR(metric(m.tracking(), "settling_time_s"), 6.5, 1e-12);
}

TEST(PathMetrics, RecoveryIsZeroWhenThePushNeverLeftTheBand) {
  MetricOptions o;
  o.push_end_s = 5.305;  // between two ticks
  MetricsAccumulator m(1.0, kControlPeriod, nullptr, o);
  for (std::int64_t k = 0; k < 1000; ++k) m.add(tick_at(k, 0, 0, 0.01));
  EXPECT_EQ(metric(m.tracking(), "recovery_time_s"), 0.0);
  EXPECT_EQ(metric(m.tracking(), "settling_time_s"), 0.0);
}

TEST(PathMetrics, TheTrackingFiguresCountOnlyTheTicksInTheWindowAndTheirRunTwinsEveryTick) {
  // The decay over 10 s; window [5, 8] s: max at 5 s = 0.3 e^-2.5 = 0.024625, and the whole
  // run's max is 0.3 at t = 0.
  MetricOptions o;
  o.window_start_s = 5.0;
  o.window_end_s = 8.0;
  MetricsAccumulator m(1.0, kControlPeriod, nullptr, o);
  add_decay(m, 1000);
  const MetricList out = m.tracking();
  EXPECT_NEAR(metric(out, "max_error_norm_m"), 0.3 * std::exp(-2.5), 1e-15);
  EXPECT_NEAR(metric(out, "run_max_error_norm_m"), 0.3, 1e-15);
  // rms over ticks 500..800 of 0.3 e^{-t/2}: the mean of 0.09 e^{-t} over 301 ticks.
  double sum = 0.0;
  for (int k = 500; k <= 800; ++k) sum += 0.09 * std::exp(-k * kControlPeriod);
  EXPECT_NEAR(metric(out, "rms_error_m"), std::sqrt(sum / 301.0), 1e-15);
  EXPECT_EQ(metric(out, "window_start_s"), 5.0);
  EXPECT_EQ(metric(out, "window_end_s"), 8.0);
  // Without a path the cross- and along-track metrics are NaN (null in metrics.json).
  EXPECT_TRUE(std::isnan(metric(out, "max_cross_track_m")));
  EXPECT_TRUE(std::isnan(metric(out, "run_rms_cross_track_m")));
}

TEST(PathMetrics, TheHeadingMaximumOverTheWindowIsNotTheStartPosesError) {
  // Issue 18: a start pose pi/2 off the reference's heading, the heading error then decaying as
  // (pi/2) e^{-t/2} over 40 s; a window from 10 s: max (pi/2) e^-5 = 0.010584, the run's pi/2.
  MetricOptions o;
  o.window_start_s = 10.0;
  MetricsAccumulator m(1.0, kControlPeriod, nullptr, o);
  for (std::int64_t k = 0; k < 4000; ++k) {
    TickRecord r = tick_at(k, 0, 0, 0.0);
    r.error.heading = M_PI / 2 * std::exp(-r.t / 2);
    m.add(r);
  }
  const MetricList out = m.tracking();
  EXPECT_NEAR(metric(out, "max_heading_error_rad"), M_PI / 2 * std::exp(-5.0), 1e-12);
  EXPECT_NEAR(metric(out, "run_max_heading_error_rad"), M_PI / 2, 1e-15);
  // The window ends with the run: the last tick's end, 40 s.
  EXPECT_NEAR(metric(out, "window_end_s"), 40.0, 1e-12);
}

TEST(PathMetrics, ARunWithNoTickHasNullFiguresNeverZeros) {
  const auto circle = make_circle(CircleParams{});
  MetricsAccumulator m(1.0, kControlPeriod, circle.get());
  for (const auto& [k, v] : m.tracking()) {
    if (k == "window_start_s" || k == "route_end_s") continue;  // the options' and the path's, not the ticks'
    EXPECT_TRUE(std::isnan(v)) << k << " = " << v;
  }
}

TEST(PathMetrics, TheMetricNamesDoNotDependOnTheOptions) {
  // The experiment engine takes the column names from a default accumulator.
  MetricOptions o;
  o.push_end_s = 1.0;
  const auto circle = make_circle(CircleParams{});
  const MetricList a = MetricsAccumulator(1.0, 1.0).tracking();
  const MetricList b = MetricsAccumulator(2.0, 0.01, circle.get(), o).tracking();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].first, b[i].first);
}

// A whole run of a scenario, keeping every tick, and its metrics.
struct RunLog {
  std::vector<TickRecord> ticks;
  MetricList metrics;
  std::vector<double> along;
  std::vector<double> cross;
};
RunLog run(const Scenario& sc) {
  Simulation sim(sc);
  MetricsAccumulator m(sim.trajectory().size_m(), sc.period_s, &sim.trajectory(), metric_options(sc));
  RunLog r;
  while (!sim.done()) {
    r.ticks.push_back(sim.tick());
    m.add(r.ticks.back());
    r.along.push_back(m.along_track_m());
    r.cross.push_back(m.cross_track_m());
  }
  r.metrics = m.tracking();
  return r;
}

// The settling time by its definition, read off the ticks: the tick after the last one out of
// the band (0 if none was), if the band then holds for `hold` to the run's end.
double settling_by_scan(const RunLog& r, double threshold, double hold, double from_s = 0.0) {
  double since = std::nan("");
  for (const auto& t : r.ticks) {
    if (t.t < from_s - 1e-9) continue;
    if (t.error.norm > threshold)
      since = std::nan("");
    else if (std::isnan(since))
      since = t.t;
  }
  const double end = r.ticks.back().t + kControlPeriod;
  return end - since >= hold ? since : std::nan("");
}

TEST(PathMetrics, PurePursuitWithoutItsSpeedLawKeepsToTheLineButFallsBehindOnIt) {
  // scenarios/line.yaml: the reference runs along x at 0.2 m/s, the robot starts 0.2 m to the
  // side. Pure pursuit with k_v = 0 drives at v_r on the longer curve onto the line, so it ends
  // on the line but behind. On a line along x, cross-track = |y| and along-track = x_ref - x = ex
  // exactly, tick by tick.
  const Scenario sc = load_scenario(kScenarios + "line.yaml",
                                    {{"controller.k_v", "0"}, {"metrics.window_start_s", "10"}}, "pure_pursuit");
  const RunLog r = run(sc);
  for (std::size_t i = 0; i < r.ticks.size(); ++i) {
    ASSERT_NEAR(r.cross[i], std::abs(r.ticks[i].pose.y), 1e-12) << "tick " << i;
    ASSERT_NEAR(r.along[i], r.ticks[i].error.ex, 1e-12) << "tick " << i;
  }
  // The first tick: 0.2 m off the line (the start pose), level with the reference.
  EXPECT_NEAR(r.cross.front(), 0.2, 1e-6);
  // After the transient (t >= 10 s): within 5 mm of the line, but 7.7 cm behind (measured
  // 0.0031 m and 0.0772 m), so the time-indexed error is nearly all lag.
  EXPECT_LT(metric(r.metrics, "max_cross_track_m"), 0.005);
  EXPECT_GT(metric(r.metrics, "rms_along_track_m"), 0.05);
  EXPECT_NEAR(metric(r.metrics, "rms_error_m"), metric(r.metrics, "rms_along_track_m"), 0.001);
  // Never back within 5 cm of the timed reference: not settled.
  EXPECT_TRUE(std::isnan(metric(r.metrics, "settling_time_s")));
}

TEST(PathMetrics, AWindowAfterTheTransientHasASmallerMaxErrorThanTheWholeRun) {
  // Kanayama on the line from 0.2 m off: the whole run's max is the start offset (~0.2 m);
  // from t = 10 s the robot is on the reference to micrometres (measured 3.2e-6 m).
  const Scenario sc = load_scenario(kScenarios + "line.yaml", {{"metrics.window_start_s", "10"}}, "kanayama");
  const RunLog r = run(sc);
  EXPECT_NEAR(metric(r.metrics, "run_max_error_norm_m"), 0.2, 0.005);
  EXPECT_LT(metric(r.metrics, "max_error_norm_m"), 1e-4);
  double worst = 0.0;
  for (const auto& t : r.ticks)
    if (t.t >= 10.0 - 1e-9) worst = std::max(worst, t.error.norm);
  EXPECT_EQ(metric(r.metrics, "max_error_norm_m"), worst);
}

TEST(PathMetrics, SettlingTimeOfARunStartingThirtyCentimetresOffIsWhenItEntersTheBandForGood) {
  // Kanayama on the line from y = 0.3 m: the error shrinks below 5 cm once and stays (measured
  // 1.93 s); the metric equals the definition read off the ticks, and the tick before it is out
  // of the band.
  const Scenario sc = load_scenario(kScenarios + "line.yaml", {{"initial_pose.y", "0.3"}}, "kanayama");
  const RunLog r = run(sc);
  const double settling = metric(r.metrics, "settling_time_s");
  EXPECT_EQ(settling, settling_by_scan(r, 0.05, 1.0));
  EXPECT_GT(settling, 0.5);
  EXPECT_LT(settling, 5.0);
  const auto k = static_cast<std::size_t>(std::llround(settling / kControlPeriod));
  EXPECT_GT(r.ticks[k - 1].error.norm, 0.05);
  EXPECT_LE(r.ticks[k].error.norm, 0.05);
  // A tighter band takes longer.
  const RunLog tight = run(load_scenario(
      kScenarios + "line.yaml", {{"initial_pose.y", "0.3"}, {"metrics.settle_threshold_m", "0.01"}}, "kanayama"));
  EXPECT_GT(metric(tight.metrics, "settling_time_s"), settling);
}

TEST(PathMetrics, RecoveryTimeAfterAPushIsFromThePushsEndBackIntoTheBand) {
  // Kanayama on the line, pushed sideways with 40 N (above the 28.9 N friction limit) from 10 s
  // for 0.3 s: it slides off and comes back (measured 4.15 s after 10.3 s).
  const Scenario sc = load_scenario(kScenarios + "line.yaml",
                                    {{"disturbance.push_start_s", "10"},
                                     {"disturbance.push_duration_s", "0.3"},
                                     {"disturbance.push_force_N", "[0, 40]"}},
                                    "kanayama");
  const RunLog r = run(sc);
  const double recovery = metric(r.metrics, "recovery_time_s");
  EXPECT_NEAR(recovery, settling_by_scan(r, 0.05, 1.0, 10.3) - 10.3, 1e-12);
  EXPECT_GT(recovery, 0.5);
  EXPECT_LT(recovery, 9.0);
  // It left the band, so the run settled only after the push.
  EXPECT_NEAR(metric(r.metrics, "settling_time_s"), 10.3 + recovery, 1e-9);
}

TEST(PathMetricsCli, MetricsJsonHasTheNewMetricsWithNullForNoPushAndTheCsvAnEmptyCell) {
  const auto dir = fresh_dir("path_metrics_cli");
  const auto res = run_cli("compare " + kScenarios +
                           "line.yaml --quiet --set duration_s=12 "
                           "--set metrics.window_start_s=10 --out " +
                           dir.string());
  ASSERT_EQ(res.exit_code, 0) << res.output;
  const std::string json = read_text(dir / "pure_pursuit" / "metrics.json");
  for (const char* key :
       {"max_cross_track_m", "rms_cross_track_m", "max_abs_along_track_m", "rms_along_track_m",
        "run_max_error_norm_m", "run_rms_error_m", "run_max_cross_track_m", "run_rms_cross_track_m",
        "run_max_abs_along_track_m", "run_rms_along_track_m", "window_start_s", "window_end_s", "settling_time_s"})
    EXPECT_NE(json.find(std::string("\"") + key + "\": "), std::string::npos) << key;
  EXPECT_NE(json.find("\"recovery_time_s\": null"), std::string::npos);
  // comparison.csv: the header names every metric; a run without a push has an empty
  // recovery_time_s cell.
  const std::string csv = read_text(dir / "comparison.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_NE(header.find(",settling_time_s,recovery_time_s,"), std::string::npos) << header;
  EXPECT_EQ(csv.find("null"), std::string::npos);
  // The resolved scenario carries the window.
  EXPECT_NE(read_text(dir / "pure_pursuit" / "scenario.resolved.yaml").find("window_start_s: 10"), std::string::npos);
}

TEST(PathMetricsCli, RefusesAWindowThatEndsBeforeItStarts) {
  const auto dir = fresh_dir("path_metrics_bad_window");
  const auto res = run_cli("run " + kScenarios +
                           "line.yaml --entry kanayama --quiet --set metrics.window_start_s=5 "
                           "--set metrics.window_end_s=3 --out " +
                           dir.string());
  EXPECT_EQ(res.exit_code, 2) << res.output;
  EXPECT_NE(res.output.find("metrics.window_end_s: must be greater than window_start_s"), std::string::npos)
      << res.output;
}

TEST(PathMetricsCli, RefusesAWindowThatStartsAfterTheRun) {
  const auto dir = fresh_dir("path_metrics_late_window");
  const auto res = run_cli("run " + kScenarios +
                           "line.yaml --entry kanayama --quiet --set metrics.window_start_s=30 "
                           "--out " +
                           dir.string());
  EXPECT_EQ(res.exit_code, 2) << res.output;
  EXPECT_NE(res.output.find("metrics.window_start_s: must be less than duration_s"), std::string::npos) << res.output;
}

}  // namespace
}  // namespace trackbench
