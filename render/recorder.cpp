#include "render/recorder.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <iostream>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "render/renderer.h"

extern char** environ;

namespace trackbench::render {

namespace {

struct EncodeJob {
  std::filesystem::path path;
  Image image;
};

// A bounded multi-consumer queue of encode jobs. Finished images go back to a free list, so
// after the first few frames no pixel buffer is allocated again.
class EncodeQueue {
 public:
  explicit EncodeQueue(std::size_t capacity) : capacity_(capacity) {}

  Image take_buffer() {
    std::lock_guard<std::mutex> lock(m_);
    if (free_.empty()) return {};
    Image img = std::move(free_.back());
    free_.pop_back();
    return img;
  }
  void give_buffer(Image img) {
    std::lock_guard<std::mutex> lock(m_);
    if (free_.size() < capacity_ + 4) free_.push_back(std::move(img));
  }

  void push(EncodeJob job) {
    std::unique_lock<std::mutex> lock(m_);
    not_full_.wait(lock, [&] { return jobs_.size() < capacity_; });
    jobs_.push_back(std::move(job));
    not_empty_.notify_one();
  }
  // Blocks until a job is available or the queue is closed and drained.
  std::optional<EncodeJob> pop() {
    std::unique_lock<std::mutex> lock(m_);
    not_empty_.wait(lock, [&] { return !jobs_.empty() || closed_; });
    if (jobs_.empty()) return std::nullopt;
    EncodeJob job = std::move(jobs_.front());
    jobs_.pop_front();
    ++in_flight_;
    not_full_.notify_one();
    return job;
  }
  void done() {
    std::lock_guard<std::mutex> lock(m_);
    --in_flight_;
    idle_.notify_all();
  }
  void wait_idle() {
    std::unique_lock<std::mutex> lock(m_);
    idle_.wait(lock, [&] { return jobs_.empty() && in_flight_ == 0; });
  }
  void close() {
    std::lock_guard<std::mutex> lock(m_);
    closed_ = true;
    not_empty_.notify_all();
  }

  void set_error(const std::string& e) {
    std::lock_guard<std::mutex> lock(m_);
    if (error_.empty()) error_ = e;
  }
  std::string error() const {
    std::lock_guard<std::mutex> lock(m_);
    return error_;
  }

 private:
  const std::size_t capacity_;
  mutable std::mutex m_;
  std::condition_variable not_full_, not_empty_, idle_;
  std::deque<EncodeJob> jobs_;
  std::vector<Image> free_;
  std::size_t in_flight_ = 0;
  bool closed_ = false;
  std::string error_;
};

double yaw_of(const Eigen::Isometry3d& pose) {
  const Eigen::Matrix3d& r = pose.linear();
  return std::atan2(r(1, 0), r(0, 0));
}

// Radius of a circle around the base link that holds every visual shape: the margin the top
// view keeps around the robot.
double robot_radius(const RobotVisual& robot) {
  double r = 0.0;
  for (const auto& s : robot.shapes) r = std::max(r, s.origin.translation().head<2>().norm() + s.size.norm() / 2.0);
  return std::max(r, 0.1);
}

std::string frame_name(std::size_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06zu.png", index);
  return name;
}

// Runs a program with stdout and stderr sent to `log`, waits, returns its exit status (or
// -1 if it could not be started).
int run_logged(const std::vector<std::string>& argv, const std::filesystem::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));  // POSIX API is not const
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv.front().c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

std::filesystem::path find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (!path) return {};
  std::string all(path);
  std::size_t start = 0;
  while (start <= all.size()) {
    const std::size_t end = std::min(all.find(':', start), all.size());
    const std::string dir = all.substr(start, end - start);
    if (!dir.empty()) {
      const std::filesystem::path candidate = std::filesystem::path(dir) / program;
      if (::access(candidate.c_str(), X_OK) == 0 && !std::filesystem::is_directory(candidate)) return candidate;
    }
    start = end + 1;
  }
  return {};
}

struct RunRecorder::Impl {
  RenderSettings settings;
  std::vector<Eigen::Vector2d> reference;
  std::filesystem::path out_dir, frames_dir;
  double margin_m = 0.5;
  int filter_check = 0;  // png_filter validated before the (slow) context is created
  Renderer renderer;
  EncodeQueue queue;
  std::vector<std::thread> workers;
  std::size_t frames = 0;
  std::optional<PoseMarker> start;
  bool finished = false;

  Impl(const RenderSettings& s, const RobotVisual& robot, std::vector<Eigen::Vector2d> ref,
       std::filesystem::path out)
      : settings(s),
        reference(std::move(ref)),
        out_dir(std::move(out)),
        frames_dir(out_dir / "frames"),
        margin_m(robot_radius(robot) * 1.2),
        filter_check((png_filter_from(s.png_filter), 0)),
        renderer(robot, s.msaa_samples, s.raster_threads),
        // Two jobs per encoder keep them busy while the next frame renders; more would only
        // hold memory (0.9 MB per 640x480 frame).
        queue(static_cast<std::size_t>(std::max(1, s.encode_threads)) * 2) {}

  void encode_loop() {
    const PngOptions png{settings.png_compression, png_filter_from(settings.png_filter)};
    while (auto job = queue.pop()) {
      if (queue.error().empty()) {
        try {
          write_png(job->path, job->image, png);
        } catch (const std::exception& e) {
          queue.set_error(e.what());
        }
      }
      queue.give_buffer(std::move(job->image));
      queue.done();
    }
  }

  void stop_workers() {
    queue.close();
    for (auto& w : workers)
      if (w.joinable()) w.join();
    workers.clear();
  }

  void throw_if_failed() const {
    if (std::string e = queue.error(); !e.empty()) throw std::runtime_error("render: " + e);
  }

  SceneFrame with_reference(const SceneFrame& f) const {
    SceneFrame copy = f;
    if (copy.reference_path.empty()) copy.reference_path = reference;
    return copy;
  }

  Camera camera_for(const SceneFrame& f, int w, int h) const {
    const double aspect = static_cast<double>(w) / h;
    switch (settings.camera) {
      case CameraKind::kTop: return fit_top_camera(scene_points(f), aspect, margin_m);
      case CameraKind::kChase: {
        const Eigen::Isometry3d base = f.link_poses.empty() ? Eigen::Isometry3d::Identity() : f.link_poses.front();
        return chase_camera(base, settings.chase_distance_m, settings.chase_height_m, settings.fov_deg, aspect);
      }
      case CameraKind::kFixed:
        return Camera::look_at(settings.camera_position, settings.camera_target, settings.fov_deg, aspect);
    }
    return fit_top_camera(scene_points(f), aspect, margin_m);
  }

  std::optional<std::string> write_video() {
    if (frames == 0) return "no frames were rendered";
    const std::filesystem::path ffmpeg = find_on_path("ffmpeg");
    if (ffmpeg.empty()) return "ffmpeg not found on PATH (apt-get install ffmpeg); frames are in " + frames_dir.string();
    const std::filesystem::path tmp = out_dir / "run.tmp.mp4", log = out_dir / "ffmpeg.log";
    char fps[32];
    std::snprintf(fps, sizeof fps, "%.6g", 1.0 / settings.every_s);  // real-time playback
    const int rc = run_logged({ffmpeg.string(), "-y", "-loglevel", "error", "-framerate", fps, "-i",
                               (frames_dir / "frame_%06d.png").string(),
                               // H.264 in yuv420p needs even sizes; pad by one pixel if odd.
                               "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-pix_fmt",
                               "yuv420p", "-movflags", "+faststart", tmp.string()},
                              log);
    if (rc != 0) {
      std::filesystem::remove(tmp);
      return "ffmpeg failed (exit " + std::to_string(rc) + "), see " + log.string();
    }
    std::filesystem::rename(tmp, out_dir / "run.mp4");
    std::filesystem::remove(log);
    return std::nullopt;
  }
};

RunRecorder::RunRecorder(const RenderSettings& settings, const RobotVisual& robot,
                         std::vector<Eigen::Vector2d> reference_path, std::filesystem::path out_dir) {
  if (!(settings.every_s > 0.0)) throw std::invalid_argument("render.every_s: expected a number > 0");
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (settings.enabled) std::filesystem::create_directories(out_dir / "frames", ec);
  if (ec) throw std::runtime_error("cannot create " + (out_dir / "frames").string() + ": " + ec.message());
  impl_ = std::make_unique<Impl>(settings, robot, std::move(reference_path), std::move(out_dir));
  if (settings.enabled)
    for (int i = 0; i < std::max(1, settings.encode_threads); ++i)
      impl_->workers.emplace_back([this] { impl_->encode_loop(); });
}

RunRecorder::~RunRecorder() {
  if (impl_) impl_->stop_workers();
}

bool RunRecorder::frame_due(double t_s) const {
  if (!impl_->settings.enabled) return false;
  // The k-th frame is due at k * every_s; the tolerance absorbs t accumulated as a sum of dt.
  const double due = static_cast<double>(impl_->frames) * impl_->settings.every_s;
  return t_s >= due - 1e-9 * std::max(1.0, due);
}

std::size_t RunRecorder::frames_added() const { return impl_->frames; }

void RunRecorder::add_frame(const SceneFrame& frame) {
  Impl& r = *impl_;
  if (r.finished) throw std::logic_error("RunRecorder::add_frame after finish");
  if (!r.settings.enabled) return;
  r.throw_if_failed();
  if (!r.start && !frame.link_poses.empty())
    r.start = PoseMarker{frame.link_poses.front().translation().head<2>(), yaw_of(frame.link_poses.front()),
                         palette::kStart};
  const SceneFrame* f = &frame;
  SceneFrame copy;
  if (frame.reference_path.empty() && !r.reference.empty()) {
    copy = r.with_reference(frame);
    f = &copy;
  }
  EncodeJob job{r.frames_dir / frame_name(r.frames), r.queue.take_buffer()};
  DrawOptions opts;
  opts.legend = r.settings.legend;
  r.renderer.render(*f, r.camera_for(*f, r.settings.width, r.settings.height), r.settings.width,
                    r.settings.height, opts, &job.image);
  r.queue.push(std::move(job));
  ++r.frames;
}

RecorderSummary RunRecorder::finish(const SceneFrame& last) {
  Impl& r = *impl_;
  if (r.finished) throw std::logic_error("RunRecorder::finish called twice");
  r.finished = true;
  r.queue.wait_idle();
  r.stop_workers();
  r.throw_if_failed();

  RecorderSummary summary;
  summary.frames = r.frames;
  const SceneFrame f = r.with_reference(last);
  DrawOptions opts;
  opts.legend = r.settings.legend;
  opts.draw_robot = false;  // the poses are the arrows; the robot would hide the path's end
  // One image for a report: anti-alias it whatever the frames use (4x costs ~3x the render
  // time under llvmpipe, a few tens of milliseconds once).
  opts.msaa_samples = std::max(r.settings.msaa_samples, 4);
  PoseMarker start;
  if (r.start) start = *r.start;
  else if (!f.driven_path.empty()) start.position = f.driven_path.front();
  else if (!f.link_poses.empty()) start.position = f.link_poses.front().translation().head<2>();
  start.colour = palette::kStart;
  if (!r.start && f.driven_path.size() >= 2) {
    const Eigen::Vector2d d = f.driven_path[1] - f.driven_path[0];
    start.heading_rad = std::atan2(d.y(), d.x());
  }
  opts.markers.push_back(start);
  if (!f.link_poses.empty())
    opts.markers.push_back(
        {f.link_poses.front().translation().head<2>(), yaw_of(f.link_poses.front()), palette::kEnd});
  const int w = r.settings.trajectory_width, h = r.settings.trajectory_height;
  const Camera cam = fit_top_camera(scene_points(f), static_cast<double>(w) / h, r.margin_m);
  const Image img = r.renderer.render(f, cam, w, h, opts);
  // One image, kept: worth the smaller file of level 6 with adaptive filters.
  summary.trajectory_png = r.out_dir / "trajectory.png";
  write_png(summary.trajectory_png, img, {6, PngFilter::kAdaptive});

  if (r.settings.video && r.settings.enabled) {
    if (auto why_not = r.write_video()) {
      summary.video_message = "no run.mp4: " + *why_not;
      std::cerr << "trackbench render: " << summary.video_message << "\n";
    } else {
      summary.video = r.out_dir / "run.mp4";
    }
  }
  return summary;
}

}  // namespace trackbench::render
