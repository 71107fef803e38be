// `trackbench bench`: how fast the testbed steps a scenario compared with a bare Bullet loop of
// the same model and settings, in one process, so the ratio is measured under the same load.
#include "apps/bench_command.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include "sim/run.h"
#include "sim/world.h"

namespace trackbench {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The same number of physics steps, with nothing around them but constant wheel targets.
double bare_loop_seconds(const Scenario& sc) {
  World world(sc.robot, sc.wheels, sc.physics, sc.initial_pose);
  const std::int64_t steps = sc.ticks() * sc.substeps;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t i = 0; i < steps; ++i) {
    world.set_wheel_targets({5.0, 5.5});
    world.step();
  }
  return seconds_since(t0);
}

double testbed_seconds(const Scenario& sc, const std::string& out_dir) {
  RunOptions options;
  options.out_dir = out_dir;  // empty: no files at all
  const auto t0 = std::chrono::steady_clock::now();
  run_scenario(sc, options);
  return seconds_since(t0);
}

}  // namespace

int run_bench(const Scenario& sc, int repeats) {
  const auto log_dir = std::filesystem::temp_directory_path() / "trackbench_bench_log";
  double bare = 1e300, quiet = 1e300, logged = 1e300;
  // Interleaved repetitions, best of each: the least disturbed by whatever else runs.
  for (int r = 0; r < repeats; ++r) {
    bare = std::min(bare, bare_loop_seconds(sc));
    quiet = std::min(quiet, testbed_seconds(sc, ""));
    logged = std::min(logged, testbed_seconds(sc, log_dir.string()));
    if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\rrepetition %d / %d", r + 1, repeats);
  }
  if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\n");
  std::filesystem::remove_all(log_dir);

  const double steps = static_cast<double>(sc.ticks() * sc.substeps);
  const double ticks = static_cast<double>(sc.ticks());
  std::printf("scenario %s: %.0f s simulated, %lld ticks of %.3f s, %d substeps (dt %.4f s), %d solver iterations\n",
              sc.name.c_str(), sc.duration_s, static_cast<long long>(sc.ticks()), sc.period_s, sc.substeps,
              sc.physics.dt_s, sc.physics.solver_iterations);
  std::printf("best of %d runs each:\n", repeats);
  std::printf("%-26s %12s %12s %12s %10s\n", "loop", "wall [s]", "steps/s", "ticks/s", "real time");
  const auto row = [&](const char* name, double s) {
    std::printf("%-26s %12.3f %12.0f %12.0f %9.1fx\n", name, s, steps / s, ticks / s, sc.duration_s / s);
  };
  row("bare Bullet loop", bare);
  row("testbed, no logging", quiet);
  row("testbed, with logging", logged);
  std::printf("ratio testbed/bare (speed): no logging %.3f, with logging %.3f\n", bare / quiet, bare / logged);
  return 0;
}

}  // namespace trackbench
