#include "render/recorder.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <future>
#include <iostream>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "core/error.h"
#include "render/renderer.h"
#include "render/text.h"

extern char** environ;

namespace trackbench::render {

namespace {

// A bounded multi-producer multi-consumer queue. push blocks while it is full: when the
// renderer or the encoders fall behind, the simulation waits instead of frames being dropped
// or memory growing.
template <typename T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity) : capacity_(capacity) {}

  void push(T item) {
    std::unique_lock<std::mutex> lock(m_);
    not_full_.wait(lock, [&] { return items_.size() < capacity_; });
    items_.push_back(std::move(item));
    not_empty_.notify_one();
  }
  // Blocks until an item is available; nothing once the queue is closed and drained.
  std::optional<T> pop() {
    std::unique_lock<std::mutex> lock(m_);
    not_empty_.wait(lock, [&] { return !items_.empty() || closed_; });
    if (items_.empty()) return std::nullopt;
    T item = std::move(items_.front());
    items_.pop_front();
    not_full_.notify_one();
    return item;
  }
  void close() {
    std::lock_guard<std::mutex> lock(m_);
    closed_ = true;
    not_empty_.notify_all();
  }

 private:
  const std::size_t capacity_;
  std::mutex m_;
  std::condition_variable not_full_, not_empty_;
  std::deque<T> items_;
  bool closed_ = false;
};

struct RenderJob {
  SceneFrame frame;
  std::size_t index = 0;
  bool final = false;  // trajectory.png from the last frame
  std::optional<PoseMarker> start;
};

struct EncodeJob {
  std::filesystem::path path;
  Image image;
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

// Threads: the caller (the simulation) only copies the frame into the render queue; one
// render thread owns the OpenGL context (created, used and destroyed there, so the context
// is never current in two threads) and hands pixels to the encoder threads.
struct RunRecorder::Impl {
  RenderSettings settings;
  PngOptions png;
  std::vector<Eigen::Vector2d> reference;
  std::filesystem::path out_dir, frames_dir;
  std::string run_name;
  std::filesystem::path font_file;  // empty when settings.text is false
  double margin_m = 0.5;
  BoundedQueue<RenderJob> render_queue{2};
  BoundedQueue<EncodeJob> encode_queue;
  std::thread render_thread;
  std::vector<std::unique_ptr<PngWriter>> writers;  // one per encoder thread
  std::vector<std::thread> encoders;
  std::size_t frames = 0;
  std::optional<PoseMarker> start;
  ChaseFollower chase{settings.chase_smoothing_s};  // render thread only: frames come in order
  bool finished = false;
  std::atomic<bool> cancelled{false};

  std::mutex m;  // guards the members below
  std::string error;
  std::vector<Image> free_images;  // pixel buffers coming back from the encoders

  Impl(const RenderSettings& s, const RobotVisual& robot, std::vector<Eigen::Vector2d> ref,
       std::filesystem::path out, std::string name)
      : settings(s),
        png{s.png_compression, png_filter_from(s.png_filter)},
        reference(std::move(ref)),
        out_dir(std::move(out)),
        frames_dir(out_dir / "frames"),
        run_name(std::move(name)),
        font_file(s.text ? find_font() : std::filesystem::path{}),
        margin_m(robot_radius(robot) * 1.2),
        // Two images per encoder keep them busy while the next frame renders; more would
        // only hold memory (0.9 MB per 640x480 frame).
        encode_queue(static_cast<std::size_t>(std::max(1, s.encode_threads)) * 2) {
    std::promise<void> ready;
    std::future<void> started = ready.get_future();
    render_thread = std::thread([this, robot, p = std::move(ready)]() mutable { render_loop(robot, std::move(p)); });
    try {
      started.get();  // rethrows a failed context creation here, in the caller
    } catch (...) {
      render_thread.join();
      throw;
    }
    if (settings.enabled) {
      // Made here, so that bad options throw in the caller; each encoder thread owns one.
      writers.resize(static_cast<std::size_t>(std::max(1, settings.encode_threads)));
      for (auto& w : writers) w = std::make_unique<PngWriter>(png);
      for (auto& w : writers) encoders.emplace_back([this, &w] { encode_loop(*w); });
    }
  }

  ~Impl() {
    // Without finish() (an exception in the loop): drop the frames not rendered yet.
    cancelled = true;
    render_queue.close();
    if (render_thread.joinable()) render_thread.join();
    encode_queue.close();
    for (auto& e : encoders)
      if (e.joinable()) e.join();
  }

  void set_error(const std::string& e) {
    std::lock_guard<std::mutex> lock(m);
    if (error.empty()) error = e;
  }
  bool failed() {
    std::lock_guard<std::mutex> lock(m);
    return !error.empty();
  }
  void throw_if_failed() {
    std::lock_guard<std::mutex> lock(m);
    if (!error.empty()) throw std::runtime_error("render: " + error);
  }
  Image take_image() {
    std::lock_guard<std::mutex> lock(m);
    if (free_images.empty()) return {};
    Image img = std::move(free_images.back());
    free_images.pop_back();
    return img;
  }
  void give_image(Image img) {
    std::lock_guard<std::mutex> lock(m);
    if (free_images.size() < 8) free_images.push_back(std::move(img));
  }

  void render_loop(const RobotVisual& robot, std::promise<void> ready) {
    std::optional<Renderer> renderer;
    try {
      renderer.emplace(robot, settings.msaa_samples, settings.raster_threads, font_file);
      ready.set_value();
    } catch (...) {
      ready.set_exception(std::current_exception());
      return;
    }
    while (auto job = render_queue.pop()) {
      if (cancelled || failed()) continue;  // drain without work
      // `reference` is immutable after construction: safe to read here.
      if (job->frame.reference_path.empty()) job->frame.reference_path = reference;
      try {
        if (job->final) {
          write_trajectory(*renderer, job->frame, job->start);
          continue;
        }
        EncodeJob out{frames_dir / frame_name(job->index), take_image()};
        DrawOptions opts = base_options();
        opts.path_fade_s = settings.path_fade_s;
        renderer->render(job->frame, camera_for(job->frame, settings.width, settings.height), settings.width,
                         settings.height, opts, &out.image);
        encode_queue.push(std::move(out));
      } catch (const std::exception& e) {
        set_error(e.what());
      }
    }
  }

  void encode_loop(PngWriter& writer) {
    while (auto job = encode_queue.pop()) {
      if (!failed()) {
        try {
          writer.write(job->path, job->image);
        } catch (const std::exception& e) {
          set_error(e.what());
        }
      }
      give_image(std::move(job->image));
    }
  }

  DrawOptions base_options() const {
    DrawOptions opts;
    opts.legend = settings.legend;
    opts.text = settings.text;
    opts.run_name = run_name;
    return opts;
  }

  void write_trajectory(Renderer& renderer, const SceneFrame& f, std::optional<PoseMarker> first) {
    DrawOptions opts = base_options();
    opts.draw_robot = false;  // the poses are the arrows; the robot would hide the path's end
    // One image for a report: anti-alias it whatever the frames use. 2 x 2 supersampling
    // rather than 4x MSAA: the same four samples a pixel, but with the frames' shader variants
    // (the first MSAA image of a process costs ~80 ms of llvmpipe compiling, ~100 ms in all
    // against ~20 ms). MSAA remains the fallback for images too large to supersample.
    opts.supersample = 2;
    opts.msaa_samples = std::max(settings.msaa_samples, 4);
    PoseMarker s;
    if (first) {
      s = *first;
    } else if (!f.driven_path.empty()) {
      s.position = f.driven_path.front();
      if (f.driven_path.size() >= 2) {
        const Eigen::Vector2d d = f.driven_path[1] - f.driven_path[0];
        s.heading_rad = std::atan2(d.y(), d.x());
      }
    } else if (!f.link_poses.empty()) {
      s.position = f.link_poses.front().translation().head<2>();
    }
    s.colour = palette::kStart;
    s.label = "start";
    opts.markers.push_back(s);
    if (!f.link_poses.empty())
      opts.markers.push_back(
          {f.link_poses.front().translation().head<2>(), yaw_of(f.link_poses.front()), palette::kEnd, "end"});
    const int w = settings.trajectory_width, h = settings.trajectory_height;
    const Camera cam = fit_top_camera(scene_points(f), static_cast<double>(w) / h, margin_m);
    // One image, kept: worth the smaller file of level 6 with adaptive filters.
    write_png(out_dir / "trajectory.png", renderer.render(f, cam, w, h, opts), {6, PngFilter::kAdaptive});
  }

  Camera camera_for(const SceneFrame& f, int w, int h) {
    const double aspect = static_cast<double>(w) / h;
    switch (settings.camera) {
      case CameraKind::kTop: return fit_top_camera(scene_points(f), aspect, margin_m);
      case CameraKind::kChase: {
        const Eigen::Isometry3d base = f.link_poses.empty() ? Eigen::Isometry3d::Identity() : f.link_poses.front();
        return chase_camera(chase.follow(base, f.t_s), settings.chase_distance_m, settings.chase_height_m,
                            settings.fov_deg, aspect);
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
                         std::vector<Eigen::Vector2d> reference_path, std::filesystem::path out_dir,
                         std::string run_name) {
  if (!(settings.every_s > 0.0)) throw std::invalid_argument("render.every_s: expected a number > 0");
  if (settings.text) (void)find_font();  // a missing font fails before any folder is made
  // A frames folder that cannot be made or written into is bad input (the --out the user
  // gave): one line and exit 2 before the run starts, rather than a failed frame later.
  const std::filesystem::path folder = settings.enabled ? out_dir / "frames" : out_dir;
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw ConfigError(folder.string() + ": cannot create the folder: " + ec.message());
  if (settings.enabled) {
    const std::filesystem::path probe = folder / ".write_probe.tmp";
    std::FILE* f = std::fopen(probe.c_str(), "wb");
    if (!f) throw ConfigError(folder.string() + ": cannot write into the folder: " + std::strerror(errno));
    std::fclose(f);
    std::filesystem::remove(probe, ec);
  }
  impl_ = std::make_unique<Impl>(settings, robot, std::move(reference_path), std::move(out_dir), std::move(run_name));
}

RunRecorder::~RunRecorder() = default;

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
                         palette::kStart, "start"};
  // The copy is the only cost on the simulation thread (a few microseconds for paths of
  // thousands of points); rendering and encoding happen on the recorder's threads.
  r.render_queue.push(RenderJob{frame, r.frames, false, std::nullopt});
  ++r.frames;
}

RecorderSummary RunRecorder::finish(const SceneFrame& last) {
  Impl& r = *impl_;
  if (r.finished) throw std::logic_error("RunRecorder::finish called twice");
  r.finished = true;
  r.render_queue.push(RenderJob{last, 0, true, r.start});
  r.render_queue.close();
  r.render_thread.join();
  r.encode_queue.close();
  for (auto& e : r.encoders) e.join();
  r.encoders.clear();
  r.throw_if_failed();

  RecorderSummary summary;
  summary.frames = r.frames;
  summary.trajectory_png = r.out_dir / "trajectory.png";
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
