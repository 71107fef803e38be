// `build/bench/controllers/nav2_bench`: the step time of Nav2's three controllers (regulated_pure_pursuit,
// graceful, mppi) in a closed kinematic loop - the ideal unicycle driven by the commanded twist at 100 Hz
// on the figure eight of scenarios/figure_eight.yaml (60 s lap, started 0.1 m off) - with their default
// parameters (mppi: K = batch_size = 1000, T = time_steps = 30). Only Controller::step is timed; the
// horizon is filled as the simulator fills it, outside the timing. Prints p50, p99 and max in
// microseconds over the 6000 ticks (after 100 warm-up ticks), of the wall clock and of the thread's CPU
// time (the CPU figures leave out the time the thread was preempted on a loaded machine). Printed, never asserted
// (docs/controllers.md has this machine's figures). Usage: nav2_bench [controller ...]
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "controllers/controller.h"
#include "core/kinematics.h"
#include "core/trajectory.h"

namespace {

using namespace trackbench;

struct Percentiles {
  double p50_us = 0.0, p99_us = 0.0, max_us = 0.0;
};
struct StepTimes {
  Percentiles wall, cpu;
  double final_error_m = 0.0;
};

double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

Percentiles percentiles(std::vector<double> us) {
  std::sort(us.begin(), us.end());
  const auto at = [&](double q) { return us[static_cast<std::size_t>(q * static_cast<double>(us.size() - 1))]; };
  return {at(0.50), at(0.99), us.back()};
}

StepTimes time_controller(const std::string& name) {
  const ControllerEntry* entry = find_controller(name);
  if (!entry) throw std::runtime_error("no controller " + name);
  ControllerSetup setup;
  setup.period_s = 0.01;
  std::unique_ptr<Controller> controller = entry->create(defaults_of(entry->params), setup);
  FigureEightParams f;
  f.period_s = 60.0;
  const auto eight = make_figure_eight(f);
  Pose2 pose = eight->sample(0.0).pose;
  pose.y -= 0.1;
  pose.theta = 0.0;
  const int warmup = 100, ticks = 6000;
  std::vector<double> us, cpu;
  us.reserve(ticks);
  cpu.reserve(ticks);
  Twist2 last{};
  for (int k = 0; k < warmup + ticks; ++k) {
    Observation obs;
    obs.t = k * setup.period_s;
    obs.pose = pose;
    obs.wheel_speeds = inverse_kinematics(setup.geometry, last);
    obs.reference = eight->sample(obs.t);
    obs.preview = controller->preview_horizon_s() > 0.0 ? eight->sample(obs.t + controller->preview_horizon_s())
                                                        : obs.reference;
    for (int i = 0; i < controller->preview_samples(); ++i)
      obs.horizon.push_back(eight->sample(obs.t + (i + 1) * setup.period_s));
    if (k == 0) controller->reset(obs);
    const double c0 = thread_cpu_us();
    const auto t0 = std::chrono::steady_clock::now();
    const Command cmd = controller->step(obs);
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = thread_cpu_us();
    if (k >= warmup) {
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      cpu.push_back(c1 - c0);
    }
    last = cmd.kind == Command::Kind::kTwist ? cmd.twist : forward_kinematics(setup.geometry, cmd.wheels);
    pose = integrate_unicycle(pose, last, setup.period_s);
  }
  StepTimes s;
  s.wall = percentiles(us);
  s.cpu = percentiles(cpu);
  s.final_error_m = tracking_error(eight->sample((warmup + ticks) * setup.period_s).pose, pose).norm;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> names;
  for (int i = 1; i < argc; ++i) names.emplace_back(argv[i]);
  if (names.empty()) names = {"regulated_pure_pursuit", "graceful", "mppi"};
  std::printf("%-24s %10s %10s %10s %10s %10s %10s %14s\n", "controller", "p50 [us]", "p99 [us]", "max [us]",
              "cpu p50", "cpu p99", "cpu max", "final |e| [m]");
  for (const std::string& name : names) {
    const StepTimes s = time_controller(name);
    std::printf("%-24s %10.1f %10.1f %10.1f %10.1f %10.1f %10.1f %14.4f\n", name.c_str(), s.wall.p50_us, s.wall.p99_us,
                s.wall.max_us, s.cpu.p50_us, s.cpu.p99_us, s.cpu.max_us, s.final_error_m);
  }
  return 0;
}
