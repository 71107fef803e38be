#include "sim/run.h"

#include "core/error.h"
#include "plugins/guard.h"
#include "sim/hil_link.h"
#include "sim/run_render.h"

#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <vector>

namespace fs = std::filesystem;

namespace trackbench {

namespace {

void append_row(std::string& line, const TickRecord& r) {
  const double values[] = {r.t,           r.pose.x,          r.pose.y,           r.pose.theta,      r.reference.pose.x,
                           r.reference.pose.y, r.reference.pose.theta, r.reference.twist.v, r.reference.twist.omega,
                           r.twist_cmd.v, r.twist_cmd.omega, r.wheels_cmd.left,  r.wheels_cmd.right, r.wheels.left,
                           r.wheels.right, r.u.left,         r.u.right,          r.error.ex,        r.error.ey,
                           r.error.norm,  r.error.heading,   r.torque.left,      r.torque.right};
  // A real robot without odometry has no measured pose: its columns (x, y, theta) and the
  // errors computed from it (ex, ey, e_norm, e_heading) are left empty, not made up.
  const auto measured_pose_column = [](size_t i) { return (i >= 1 && i <= 3) || (i >= 17 && i <= 20); };
  line.clear();
  for (size_t i = 0; i < sizeof values / sizeof values[0]; ++i) {
    if (i) line += ',';
    if (!r.has_pose && measured_pose_column(i)) continue;
    line += number_to_text(values[i]);
  }
  line += '\n';
}

class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled && isatty(STDERR_FILENO)) {}
  void update(double t, double duration, double wall_s) {
    if (!enabled_) return;
    if (wall_s - last_ < 0.2 && t < duration) return;
    last_ = wall_s;
    std::fprintf(stderr, "\r[%3.0f%%] t = %.1f / %.1f s, %.0fx real time   ", 100.0 * t / duration, t, duration,
                 wall_s > 0 ? t / wall_s : 0.0);
    std::fflush(stderr);
  }
  void finish() {
    if (enabled_) std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_;
  double last_ = -1.0;
};


// What is not finite in a tick's record ("x = nan, wl = inf"), or "" when everything is. A pose
// left blank on purpose (a real robot without odometry) does not count.
std::string non_finite_state(const TickRecord& r) {
  std::string bad;
  const auto check = [&bad](const char* name, double v) {
    if (std::isfinite(v)) return;
    bad += (bad.empty() ? "" : ", ") + std::string(name) + " = " + (std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf");
  };
  if (r.has_pose) {
    check("x", r.pose.x);
    check("y", r.pose.y);
    check("theta", r.pose.theta);
  }
  check("x_ref", r.reference.pose.x);
  check("y_ref", r.reference.pose.y);
  check("wl", r.wheels.left);
  check("wr", r.wheels.right);
  check("ul", r.u.left);
  check("ur", r.u.right);
  check("tau_l", r.torque.left);
  check("tau_r", r.torque.right);
  return bad;
}

bool is_frame_name(const std::string& name) {
  // frame_NNNNNN.png, or its temporary frame_NNNNNN.png.tmp
  const std::string stem = "frame_", ext = ".png";
  std::size_t i = stem.size();
  if (name.compare(0, stem.size(), stem) != 0) return false;
  while (i < name.size() && std::isdigit(static_cast<unsigned char>(name[i]))) ++i;
  if (i == stem.size()) return false;
  const std::string rest = name.substr(i);
  return rest == ext || rest == ext + ".tmp";
}

// Removes the files in `dir` that `is_output` accepts, then `dir` if that left it empty; a folder
// holding anything else is the user's and stays. Listed first, removed after: removing while a
// directory is being read may skip entries.
void remove_outputs_in(const fs::path& dir, const std::function<bool(const std::string&)>& is_output) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  std::vector<fs::path> outputs;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.is_regular_file(ec) && is_output(entry.path().filename().string())) outputs.push_back(entry.path());
  for (const auto& p : outputs) fs::remove(p, ec);
  if (fs::is_empty(dir, ec)) fs::remove(dir, ec);
}

}  // namespace

void remove_earlier_run_outputs(const std::string& dir) {
  static const std::set<std::string> files = {
      "trajectory.csv", "metrics.json", "scenario.resolved.yaml", "trajectory.png", "run.mp4",
      // the temporaries of an interrupted or crashed run
      ".trajectory.csv.tmp", ".metrics.json.tmp", ".scenario.resolved.yaml.tmp", "trajectory.png.tmp",
      "run.tmp.mp4", "ffmpeg.log"};
  // What `trackbench plot DIR` writes into DIR/plots: plots of the earlier run.
  static const std::set<std::string> plots = {"xy",    "position_error", "heading_error",
                                              "wheels", "metrics",        "sweep"};
  std::error_code ec;
  for (const auto& name : files) fs::remove(fs::path(dir) / name, ec);
  remove_outputs_in(fs::path(dir) / "frames", is_frame_name);
  remove_outputs_in(fs::path(dir) / "plots", [](const std::string& name) {
    const fs::path p(name);
    return plots.count(p.stem().string()) != 0 && (p.extension() == ".png" || p.extension() == ".svg");
  });
}

AtomicFile::AtomicFile(const std::string& dir, const std::string& name)
    : final_(fs::path(dir) / name), temp_(fs::path(dir) / ("." + name + ".tmp")) {
  // Listed first, so that a crash in a plugin's code removes it (plugins/guard.h).
  register_temporary(temp_.string());
  out_.open(temp_, std::ios::binary | std::ios::trunc);
  if (!out_) {
    unregister_temporary(temp_.string());
    throw std::runtime_error("cannot write " + temp_.string());
  }
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  out_.close();
  std::error_code ec;
  fs::remove(temp_, ec);
  unregister_temporary(temp_.string());
}

void AtomicFile::commit() {
  out_.close();
  if (!out_) throw std::runtime_error("error writing " + temp_.string());
  fs::rename(temp_, final_);
  committed_ = true;
  unregister_temporary(temp_.string());
}

const char* trajectory_csv_header() {
  return "t,x,y,theta,x_ref,y_ref,theta_ref,v_ref,omega_ref,v_cmd,omega_cmd,wl_cmd,wr_cmd,wl,wr,ul,ur,ex,ey,"
         "e_norm,e_heading,tau_l,tau_r\n";
}

void write_file_atomically(const std::string& dir, const std::string& name, const std::string& content) {
  AtomicFile f(dir, name);
  f.stream() << content;
  f.commit();
}

RunResult run_scenario(const Scenario& scenario, const RunOptions& options) {
  // A plugin's or Python controller's code runs on its own thread; the run's one waits on it and
  // looks at the stop flag meanwhile (plugins/guard.h).
  const RunStopScope stop_scope(options.stop);
  const bool write = !options.out_dir.empty();
  if (write) {
    // A folder that cannot be made is bad input (a file in the way, a read-only place): one line, exit 2.
    std::error_code ec;
    fs::create_directories(options.out_dir, ec);
    if (ec) throw ConfigError(options.out_dir + ": cannot create the output folder: " + ec.message());
    remove_earlier_run_outputs(options.out_dir);
  }
  std::unique_ptr<AtomicFile> csv;
  if (write && options.log_trajectory && scenario.write_trajectory) {
    csv = std::make_unique<AtomicFile>(options.out_dir, "trajectory.csv");
    csv->stream() << trajectory_csv_header();
  }

  // Hardware in the loop: the remote controller or plant exists (unarmed) before the Simulation
  // is built with it; the board is armed only once everything slow is done, right before the
  // first tick, so building the world or the first frame never eats the link's watchdog.
  HilLink hil(scenario, options.quiet);
  const auto hil_failed = [&hil](std::string why) {
    hil.finish();
    RunResult failed;
    failed.status = "fault";
    failed.message = std::move(why);
    return failed;
  };
  if (std::string why = hil.open(); !why.empty()) return hil_failed(std::move(why));
  Simulation sim(scenario, hil.take_plant(), hil.take_controller());
  // Frames only read the simulation: trajectory.csv is the same with and without them.
  std::unique_ptr<RunFrames> frames;
  if (write && scenario.render.boolean("enabled")) {
    frames = std::make_unique<RunFrames>(scenario, sim.trajectory(), options.out_dir);
    frames->start(sim);
  }
  // A board that does not answer ends the run here (bounded by hil.arm_timeout_s) with nothing
  // written: the first frame goes too (and frames/, unless it holds files of the user's).
  if (std::string why = hil.arm(); !why.empty()) {
    if (frames) {
      frames.reset();
      remove_earlier_run_outputs(options.out_dir);
    }
    return hil_failed(std::move(why));
  }
  MetricsAccumulator metrics(sim.trajectory().size_m(), scenario.period_s, &sim.trajectory(), metric_options(scenario));
  // On a slope or among boxes: how far the chassis left the surface (the flat floor's metrics.json
  // stays as it was).
  std::optional<TrackMeter> track_meter;  // a skid steer's effective track
  if (scenario.wheels.skid_steer())
    track_meter.emplace(scenario.wheels.geometry.wheel_radius_m, scenario.period_s, metric_options(scenario));
  std::optional<ChassisExcursion> excursion;
  if (sim.bullet() && !scenario.physics.ground.flat())
    excursion.emplace(scenario.physics.ground, sim.bullet()->world().root_transform());
  StepTimeMeter step_times(scenario.period_s);
  Progress progress(options.progress);
  const auto start = std::chrono::steady_clock::now();
  const auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };

  RunResult result;
  result.status = "completed";
  std::string line;
  while (!sim.done()) {
    if (options.stop && options.stop->load()) {
      result.status = "interrupted";
      break;
    }
    TickRecord rec;
    try {
      rec = sim.tick();
    } catch (const ControllerFailure& e) {
      // The failed tick changed nothing (the controller runs before the plant): the outputs hold
      // every tick before it.
      result.status = "controller_error";
      result.message = e.what();
      break;
    } catch (const ControllerTimeout& e) {  // a plugin's or Python step past its deadline, likewise
      result.status = "controller_timeout";
      result.message = e.what();
      break;
    } catch (const ControllerInterrupted&) {  // the stop flag, while a plugin's step ran
      result.status = "interrupted";
      break;
    }
    if (const std::string bad = non_finite_state(rec); !bad.empty()) {
      result.status = "non_finite";
      result.message = "the robot's state went non-finite at tick " + std::to_string(rec.k) + " (t = " +
                       number_to_text(rec.t) + " s): " + bad + "; the outputs stop at the tick before";
      break;
    }
    hil.annotate(rec);
    metrics.add(rec);
    step_times.add(rec.step_time_s);
    if (track_meter) track_meter->add(rec);
    if (excursion) excursion->add(sim.bullet()->world().root_transform());
    if (csv) {
      append_row(line, rec);
      csv->stream() << line;
    }
    if (frames) frames->after_tick(sim, rec);
    if (options.on_tick) options.on_tick(sim, rec);
    progress.update(sim.time_s(), scenario.duration_s, wall());
    // A latched watchdog ends the run at the tick it latched (recorded above, with zero
    // commands): only a re-arm clears it and a run never re-arms itself, so the ticks after it
    // would say nothing about the controller and, paced to the wall clock, only cost time.
    if (hil.fault_latched()) {
      result.status = "fault";
      result.message = hil.fault_message(rec.t);
      break;
    }
  }
  progress.finish();
  result.wall_time_s = wall();
  hil.finish();  // DISARM (up to 0.2 s for its ACK, not counted as loop time): motors to zero
  result.ticks = sim.ticks_done();

  const Pose2 end = sim.plant().measure().pose;
  result.metrics = metrics.tracking();
  const double sim_time = sim.time_s();
  result.metrics.insert(result.metrics.end(),
                        {{"final_x_m", end.x},
                         {"final_y_m", end.y},
                         {"final_theta_rad", end.theta},
                         {"sim_time_s", sim_time},
                         {"wall_time_s", result.wall_time_s},
                         {"real_time_factor", result.wall_time_s > 0 ? sim_time / result.wall_time_s : 0.0},
                         {"control_ticks", static_cast<double>(result.ticks)},
                         {"physics_steps", static_cast<double>(sim.bullet() ? sim.bullet()->physics_steps() : 0)}});
  {
    const MetricList compute = step_times.metrics();
    result.metrics.insert(result.metrics.end(), compute.begin(), compute.end());
  }
  if (excursion) {
    const MetricList chassis = excursion->metrics();
    result.metrics.insert(result.metrics.end(), chassis.begin(), chassis.end());
  }
  if (track_meter) {
    const MetricList track = track_meter->metrics();
    result.metrics.insert(result.metrics.end(), track.begin(), track.end());
  }
  const MetricList link = hil.metrics();  // empty unless hil.mode is not off
  result.metrics.insert(result.metrics.end(), link.begin(), link.end());

  // An interrupted run leaves no outputs under their real names: the temporaries are removed.
  // A faulted one is a result (how the link failed and what the robot did), so it is written.
  if (!write || result.status == "interrupted") return result;
  if (frames) {
    const render::RecorderSummary summary = frames->finish(sim);
    result.metrics.emplace_back("frames_written", static_cast<double>(summary.frames));
  }
  if (csv) csv->commit();
  std::vector<std::pair<std::string, std::string>> strings{{"scenario", scenario.name},
                                                           {"status", result.status},
                                                           {"reference", scenario.reference.choice},
                                                           {"controller", scenario.controller.choice},
                                                           {"inner_loop", scenario.inner_loop.choice}};
  for (auto& s : hil.strings()) strings.push_back(std::move(s));
  if (!result.message.empty()) strings.emplace_back("message", result.message);
  write_file_atomically(options.out_dir, "metrics.json", metrics_json(strings, result.metrics));
  write_file_atomically(options.out_dir, "scenario.resolved.yaml", scenario.resolved_yaml);
  return result;
}

}  // namespace trackbench
