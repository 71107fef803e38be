// `trackbench bench`: how fast the testbed steps a scenario compared with a bare Bullet loop of
// the same model and settings, in one process, so the ratio is measured under the same load.
#include "apps/bench_command.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>

#include "sim/run.h"
#include "sim/world.h"

namespace trackbench {

namespace {

// CPU time of the whole process (every thread: physics, render, encoders) [s]. Under load the
// wall times scatter; the CPU spent per frame stays comparable.
double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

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

double testbed_seconds(const Scenario& sc, const std::string& out_dir, double* cpu_s = nullptr) {
  RunOptions options;
  options.out_dir = out_dir;  // empty: no files at all
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = process_cpu_s();
  run_scenario(sc, options);
  if (cpu_s) *cpu_s = std::min(*cpu_s, process_cpu_s() - c0);
  return seconds_since(t0);
}

// The same run on the kinematic plant (plant.model: kinematic), no files: the screening plant.
// A scenario it cannot take (a push, a payload) is run without them: only the speed is measured.
double kinematic_seconds(const Scenario& sc) {
  Scenario kinematic = sc;
  kinematic.plant.model = Scenario::PlantSettings::Model::kKinematic;
  RunOptions options;
  const auto t0 = std::chrono::steady_clock::now();
  run_scenario(kinematic, options);
  return seconds_since(t0);
}

// The same run with a 640x480 frame every 0.1 s of simulated time written to disk, with or
// without the labels (legend names, time, scale bar, ticks).
// Bytes of the PNG files in out_dir/frames.
std::uintmax_t frames_bytes(const std::filesystem::path& out_dir) {
  std::uintmax_t bytes = 0;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(out_dir / "frames", ec))
    if (e.path().extension() == ".png") bytes += e.file_size(ec);
  return bytes;
}

// The 1-minute load average: the machine is shared, and the wall-clock figures mean little
// above about 1.5 on 2 cores.
double load_average() {
  double load[1] = {0.0};
  return getloadavg(load, 1) == 1 ? load[0] : -1.0;
}

double framed_seconds(const Scenario& sc, const std::string& out_dir, std::int64_t* frames, bool text, double* cpu_s) {
  Scenario framed = sc;
  framed.render.set("enabled", true);
  framed.render.set("text", text);
  framed.render.set("every_s", 0.1);
  framed.render.set("width", std::int64_t{640});
  framed.render.set("height", std::int64_t{480});
  RunOptions options;
  options.out_dir = out_dir;
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = process_cpu_s();
  const RunResult r = run_scenario(framed, options);
  const double s = seconds_since(t0);
  *cpu_s = std::min(*cpu_s, process_cpu_s() - c0);
  for (const auto& [k, v] : r.metrics)
    if (k == "frames_written") *frames = static_cast<std::int64_t>(v);
  return s;
}

}  // namespace

int run_bench(const Scenario& sc, int repeats) {
  const auto log_dir = std::filesystem::temp_directory_path() / "trackbench_bench_log";
  const auto frames_dir = std::filesystem::temp_directory_path() / "trackbench_bench_frames";
  double bare = 1e300, quiet = 1e300, logged = 1e300, framed = 1e300, plain = 1e300, kinematic = 1e300;
  double logged_cpu = 1e300, framed_cpu = 1e300, plain_cpu = 1e300;  // [s] process CPU, best of the repeats
  std::int64_t frames = 0;
  std::uintmax_t bytes_text = 0, bytes_plain = 0;  // [B] of the frames of one run
  const double load_before = load_average();
  // Interleaved repetitions, best of each: the least disturbed by whatever else runs.
  for (int r = 0; r < repeats; ++r) {
    bare = std::min(bare, bare_loop_seconds(sc));
    quiet = std::min(quiet, testbed_seconds(sc, ""));
    kinematic = std::min(kinematic, kinematic_seconds(sc));
    logged = std::min(logged, testbed_seconds(sc, log_dir.string(), &logged_cpu));
    framed = std::min(framed, framed_seconds(sc, frames_dir.string(), &frames, true, &framed_cpu));
    bytes_text = frames_bytes(frames_dir);
    std::filesystem::remove_all(frames_dir);
    plain = std::min(plain, framed_seconds(sc, frames_dir.string(), &frames, false, &plain_cpu));
    bytes_plain = frames_bytes(frames_dir);
    std::filesystem::remove_all(frames_dir);
    if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\rrepetition %d / %d", r + 1, repeats);
  }
  if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\n");
  std::filesystem::remove_all(log_dir);

  const double steps = static_cast<double>(sc.ticks() * sc.substeps);
  const double ticks = static_cast<double>(sc.ticks());
  std::printf("scenario %s: %.0f s simulated, %lld ticks of %.3f s, %d substeps (dt %.4f s), %d solver iterations\n",
              sc.name.c_str(), sc.duration_s, static_cast<long long>(sc.ticks()), sc.period_s, sc.substeps,
              sc.physics.dt_s, sc.physics.solver_iterations);
  std::printf("best of %d runs each; load average %.2f before, %.2f after (on %ld cores)\n", repeats, load_before,
              load_average(), sysconf(_SC_NPROCESSORS_ONLN));
  std::printf("%-28s %12s %12s %12s %10s\n", "loop", "wall [s]", "steps/s", "ticks/s", "real time");
  const auto row = [&](const char* name, double s) {
    std::printf("%-28s %12.3f %12.0f %12.0f %9.1fx\n", name, s, steps / s, ticks / s, sc.duration_s / s);
  };
  row("bare Bullet loop", bare);
  row("testbed, no logging", quiet);
  row("testbed, with logging", logged);
  row("testbed, logging + frames", framed);
  row("  frames without text", plain);
  row("kinematic plant, no logging", kinematic);
  std::printf("ratio testbed/bare (speed): no logging %.3f, with logging %.3f\n", bare / quiet, bare / logged);
  std::printf("kinematic plant: %.0f ticks/s against Bullet's %.0f ticks/s: %.1fx faster\n", ticks / kinematic,
              ticks / quiet, quiet / kinematic);
  const double n = static_cast<double>(frames);
  std::printf("frames: %lld PNG files of 640x480 (one per 0.1 s simulated), written while the physics runs:\n",
              static_cast<long long>(frames));
  std::printf("  with text:    %.0f frames/s; the run takes %.2fx the run without frames; %.1f kB per frame\n",
              n / framed, framed / logged, static_cast<double>(bytes_text) / n / 1e3);
  std::printf("  without text: %.0f frames/s; the run takes %.2fx the run without frames; %.1f kB per frame\n",
              n / plain, plain / logged, static_cast<double>(bytes_plain) / n / 1e3);
  std::printf("  text costs %+.1f %% of the framed run's wall time (%+.2f ms per frame)\n",
              100.0 * (framed - plain) / plain, 1e3 * (framed - plain) / n);
  // CPU per frame over the run without frames: render + read-back + text + PNG encode + write.
  const double cpu_text = 1e3 * (framed_cpu - logged_cpu) / n, cpu_plain = 1e3 * (plain_cpu - logged_cpu) / n;
  std::printf("  CPU per frame (all threads, over the run without frames): %.2f ms with text, %.2f ms without: "
              "text %+.1f %%\n", cpu_text, cpu_plain, 100.0 * (cpu_text - cpu_plain) / cpu_plain);
  return 0;
}

}  // namespace trackbench
