// Times Controller::step() of the controllers in kCases, each in a closed loop with a kinematic
// unicycle (the commanded wheel speeds integrated exactly, no motor) on a figure eight of 2 m by
// 1 m at a lap per 20 s (peak 0.44 m/s), started 0.1 m to the side and 0.2 rad off, at 10 ms with
// the horizon filled as the simulator fills it. Prints p50, p99 and max in microseconds of the
// wall clock (steady_clock around each step()) and p50, p99 of the thread's CPU time (which
// leaves out the time the thread was preempted on a loaded machine). Printed, never asserted.
// To add a controller, add a row to kCases: its registry name and the parameters to set (the
// others keep their defaults). In the loop itself every step is timed as well (metrics.json's
// step_time_* figures, docs/outputs.md).
//
// Usage: controller_bench [TICKS] [NAME...]   (default 6000 ticks, every row)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "controllers/controller.h"
#include "core/kinematics.h"
#include "core/trajectory.h"

namespace {

using namespace trackbench;

struct BenchCase {
  const char* label;      // printed
  const char* controller; // registry name
  std::vector<std::pair<std::string, double>> params;  // number or integer keys
  double p99_floor_us;    // the floor for the p99 (0: none)
};

// The table: one row per configuration timed.
const std::vector<BenchCase> kCases = {
    {"mpc_ltv N=20", "mpc_ltv", {{"horizon", 20}}, 300.0},
    {"nmpc N=20 (RTI)", "nmpc", {{"horizon", 20}}, 1000.0},
    {"mpc_ltv N=40", "mpc_ltv", {{"horizon", 40}}, 0.0},
    {"nmpc N=40 (RTI)", "nmpc", {{"horizon", 40}}, 0.0},
    {"mppi K=1000 T=30", "mppi", {{"batch_size", 1000}, {"time_steps", 30}}, 5000.0},
    {"regulated_pp", "regulated_pure_pursuit", {}, 0.0},
    {"graceful", "graceful", {}, 0.0},
    {"polar", "polar", {}, 0.0},
    {"lqr_tracking", "lqr_tracking", {}, 0.0},
    {"kanayama", "kanayama", {}, 0.0},
    {"pure_pursuit", "pure_pursuit", {}, 0.0},
};

double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

std::unique_ptr<Controller> make(const BenchCase& c, const ControllerSetup& setup) {
  const ControllerEntry* entry = find_controller(c.controller);
  if (!entry) {
    std::fprintf(stderr, "controller_bench: no controller named %s\n", c.controller);
    std::exit(2);
  }
  ParamSet params = defaults_of(entry->params);
  for (const auto& [key, value] : c.params) {
    const auto spec = std::find_if(entry->params.begin(), entry->params.end(),
                                   [&](const ParamSpec& s) { return s.key == key; });
    if (spec == entry->params.end()) {
      std::fprintf(stderr, "controller_bench: %s has no parameter %s\n", c.controller, key.c_str());
      std::exit(2);
    }
    if (spec->type == ParamType::kInteger)
      params.set(key, static_cast<std::int64_t>(std::llround(value)));
    else
      params.set(key, value);
  }
  if (entry->check) {
    const std::string problem = entry->check(params);
    if (!problem.empty()) {
      std::fprintf(stderr, "controller_bench: %s: %s\n", c.controller, problem.c_str());
      std::exit(2);
    }
  }
  return entry->create(params, setup);
}

struct Timing {
  double p50 = 0, p99 = 0, max = 0, cpu_p50 = 0, cpu_p99 = 0, final_error = 0;
};

Timing run(const BenchCase& c, long ticks) {
  ControllerSetup setup;
  setup.period_s = 0.01;
  setup.max_wheel_speed_radps = 30.0;
  const auto controller = make(c, setup);
  FigureEightParams f;
  f.period_s = 20.0;
  const auto eight = make_figure_eight(f);
  Pose2 pose = eight->sample(0.0).pose;
  pose.y -= 0.1;
  pose.theta += 0.2;
  WheelSpeeds wheels{};
  std::vector<double> us, cpu;
  us.reserve(static_cast<std::size_t>(ticks));
  cpu.reserve(static_cast<std::size_t>(ticks));
  const int samples = controller->preview_samples();
  Timing out;
  for (long k = 0; k < ticks; ++k) {
    const double t = static_cast<double>(k) * setup.period_s;
    Observation obs;
    obs.t = t;
    obs.pose = pose;
    obs.wheel_speeds = wheels;
    obs.reference = eight->sample(t);
    obs.preview = controller->preview_horizon_s() > 0 ? eight->sample(t + controller->preview_horizon_s()) : obs.reference;
    for (int i = 0; i < samples; ++i) obs.horizon.push_back(eight->sample(t + (i + 1) * setup.period_s));
    if (k == 0) controller->reset(obs);
    const double cpu_start = thread_cpu_us();
    const auto start = std::chrono::steady_clock::now();
    const Command cmd = controller->step(obs);
    const auto stop = std::chrono::steady_clock::now();
    cpu.push_back(thread_cpu_us() - cpu_start);
    us.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
    wheels = cmd.kind == Command::Kind::kWheelSpeeds ? cmd.wheels : inverse_kinematics(setup.geometry, cmd.twist);
    wheels.left = std::clamp(wheels.left, -30.0, 30.0);
    wheels.right = std::clamp(wheels.right, -30.0, 30.0);
    pose = integrate_unicycle(pose, forward_kinematics(setup.geometry, wheels), setup.period_s);
    out.final_error = tracking_error(eight->sample(t + setup.period_s).pose, pose).norm;
  }
  std::sort(us.begin(), us.end());
  std::sort(cpu.begin(), cpu.end());
  // Nearest rank on the sorted times.
  auto pct = [](const std::vector<double>& v, double p) {
    return v[static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size()))) - 1];
  };
  out.p50 = pct(us, 0.50);
  out.p99 = pct(us, 0.99);
  out.max = us.back();
  out.cpu_p50 = pct(cpu, 0.50);
  out.cpu_p99 = pct(cpu, 0.99);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  long ticks = 6000;
  std::vector<std::string> names;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "-h" || std::string(argv[i]) == "--help") {
      std::printf("Usage: controller_bench [TICKS] [CONTROLLER...]\n"
                  "Times Controller::step() of each row of its table (or of the controllers named) in a closed\n"
                  "kinematic loop on a figure eight at 10 ms: p50, p99, max of the wall clock and p50, p99 of\n"
                  "the thread's CPU time, in microseconds, with the issue's p99 floor where there is one.\n"
                  "Default 6000 ticks. Printed, never asserted.\n");
      return 0;
    }
    char* end = nullptr;
    const long n = std::strtol(argv[i], &end, 10);
    if (end && *end == '\0' && n > 0)
      ticks = n;
    else
      names.emplace_back(argv[i]);
  }
  std::printf("step() per tick, %ld ticks, figure eight at 10 ms, kinematic unicycle\n", ticks);
  std::printf("%-18s %10s %10s %10s %10s %10s %12s %14s\n", "controller", "p50 [us]", "p99 [us]", "max [us]", "cpu p50",
              "cpu p99", "p99 floor", "final |e| [m]");
  for (const BenchCase& c : kCases) {
    if (!names.empty() && std::find(names.begin(), names.end(), c.controller) == names.end()) continue;
    const Timing t = run(c, ticks);
    char floor[32] = "-";
    if (c.p99_floor_us > 0)
      std::snprintf(floor, sizeof floor, "%s %.0f", t.p99 <= c.p99_floor_us ? "ok <=" : "OVER", c.p99_floor_us);
    std::printf("%-18s %10.1f %10.1f %10.1f %10.1f %10.1f %12s %14.2e\n", c.label, t.p50, t.p99, t.max, t.cpu_p50,
                t.cpu_p99, floor, t.final_error);
  }
  return 0;
}
