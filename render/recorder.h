// What the simulation loop calls: renders frames of a run and writes them as PNG files on
// background threads, then the top-view trajectory image and optionally a video.
//
//   RunRecorder rec(settings, robot_visual, reference_points, run_dir);
//   for (each tick) {
//     ... physics, record trajectory.csv ...
//     if (rec.frame_due(t)) rec.add_frame(scene_frame_at(t));   // const in, nothing out
//   }
//   rec.finish(scene_frame_at(t_end));
//
// The recorder only reads the frames it is given, so a run with and without frames is the
// same simulation. add_frame renders on the calling thread (about 3 ms at 640x480) and
// hands the pixels to the encoder threads through a bounded queue: memory stays bounded
// and, when the encoders fall behind, add_frame waits instead of dropping frames.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "render/scene.h"
#include "render/settings.h"

namespace trackbench::render {

struct RecorderSummary {
  std::size_t frames = 0;                       // files written under frames/
  std::filesystem::path trajectory_png;         // empty if finish() was not reached
  std::optional<std::filesystem::path> video;   // run.mp4 when it was written
  std::string video_message;                    // why there is no video, or empty
};

class RunRecorder {
 public:
  // Creates out_dir/frames (for frames) and the OpenGL context, and finds the font when
  // settings.text (find_font()); throws std::runtime_error if any fails, before a frame is
  // written, and ConfigError (core/error.h, exit 2 in the CLI) for a folder that cannot be
  // created or written into, naming it. reference_path is drawn when a frame's own reference_path is empty. run_name
  // labels the driven path and heads every picture.
  RunRecorder(const RenderSettings& settings, const RobotVisual& robot,
              std::vector<Eigen::Vector2d> reference_path, std::filesystem::path out_dir,
              std::string run_name = {});
  ~RunRecorder();  // joins the encoder threads; files already queued are still written
  RunRecorder(const RunRecorder&) = delete;
  RunRecorder& operator=(const RunRecorder&) = delete;

  // True when a frame is due at simulated time t_s: frames at t = 0, every_s, 2 every_s, ...
  // (counted, not accumulated, so a run of duration D gives floor(D / every_s + 1e-9) + 1
  // frames). Always false when settings.enabled is false.
  bool frame_due(double t_s) const;

  // Renders the frame and queues frames/frame_NNNNNN.png (N = frames added so far). Throws
  // std::runtime_error if an earlier frame could not be written.
  void add_frame(const SceneFrame& frame);

  // Waits for every queued frame, writes trajectory.png (reference, driven path, start and
  // end pose; always, also when frames are disabled) and run.mp4 if settings.video. The
  // video is best effort: without ffmpeg the summary (and one line on stderr) says so.
  // Throws std::runtime_error if a frame or the trajectory image could not be written.
  RecorderSummary finish(const SceneFrame& last);

  std::size_t frames_added() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Searches PATH for an executable; empty if there is none.
std::filesystem::path find_on_path(const std::string& program);

}  // namespace trackbench::render
