// Off-screen OpenGL renderer (OSMesa, llvmpipe) of a SceneFrame. No GL type leaks out of
// this header: the context and every GL object live behind the pimpl in renderer.cpp.
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "render/camera.h"
#include "render/image.h"
#include "render/scene.h"

namespace trackbench::render {

// Colours of the scene, fixed so every picture of the project reads the same way.
namespace palette {
inline const Eigen::Vector3f kSky{0.87f, 0.90f, 0.94f};
inline const Eigen::Vector3f kGround{0.96f, 0.96f, 0.94f};
inline const Eigen::Vector3f kGridLine{0.72f, 0.73f, 0.75f};
inline const Eigen::Vector3f kReference{0.12f, 0.38f, 0.85f};  // blue
inline const Eigen::Vector3f kDriven{0.95f, 0.50f, 0.05f};     // orange
inline const Eigen::Vector3f kStart{0.10f, 0.65f, 0.25f};      // green
inline const Eigen::Vector3f kEnd{0.50f, 0.20f, 0.70f};        // purple (not the x axis' red)
inline const Eigen::Vector3f kAxisX{0.85f, 0.15f, 0.15f};      // REP-103 / RViz: x red
inline const Eigen::Vector3f kAxisY{0.15f, 0.70f, 0.20f};      //                 y green
// The robot's body when its URDF colour is too close to a path's (closer than
// kRobotMinDistance in RGB, 0-1 per channel): slate, far from every path and marker colour.
inline const Eigen::Vector3f kRobot{0.30f, 0.32f, 0.36f};
// Boxes on the floor (ground.boxes): sand, far from the paths, markers and the robot.
inline const Eigen::Vector3f kObstacle{0.72f, 0.58f, 0.38f};
inline constexpr float kRobotMinDistance = 0.3f;
}  // namespace palette

// Planar pose markers for the trajectory image: an arrow on the ground at a pose.
struct PoseMarker {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // [m] world
  double heading_rad = 0.0;
  Eigen::Vector3f colour = palette::kStart;
  std::string label;  // its legend entry ("start"); empty: none
};

struct DrawOptions {
  bool legend = true;                  // a swatch per path (and robot, markers), top-left corner
  // Labels from the font: names in the legend, run name and time at the top right and, in
  // the top view, a scale bar and axis ticks. Off: the legend has swatches only.
  bool text = true;
  std::string run_name;                // the driven path's legend label and the title; empty: "driven"
  bool show_time = true;               // "t = 12.30 s" from SceneFrame::t_s under the run name
  std::vector<PoseMarker> markers;     // start / end poses
  // [s] > 0: driven path older than this fades towards the ground colour, to 75 % at twice
  // the age (needs SceneFrame::driven_t_s); 0: drawn in full colour (trajectory.png).
  double path_fade_s = 0.0;
  bool draw_robot = true;
  int msaa_samples = -1;               // -1: the renderer's default; 0 or 1: off
  // > 1: anti-aliasing by drawing at this many times the width and height and averaging down
  // (the layout, line widths and text stay those of the final size). llvmpipe needs no new
  // shader variants for it, which MSAA costs (~80 ms the first time in a process). Falls back
  // to msaa_samples when the enlarged image would pass GL's limit or 4096 x 4096 pixels.
  int supersample = 1;
};

class Renderer {
 public:
  // Creates the OSMesa context (core profile 3.3) and uploads the robot's meshes.
  // msaa_samples is the default anti-aliasing (clamped to GL_MAX_SAMPLES). Warns on
  // stderr when the driver is softpipe. raster_threads sets LP_NUM_THREADS unless the
  // environment already has it; it only takes effect for the first context of the process.
  // font_file is the TrueType font of the labels; empty: find_font() (render/text.h) on the
  // first frame that has text. Throws std::runtime_error if no context can be created or
  // the font cannot be loaded.
  explicit Renderer(RobotVisual robot, int msaa_samples = 4, int raster_threads = 0,
                    std::filesystem::path font_file = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Renders one frame into `out` (resized as needed, buffers reused between calls). One
  // thread at a time: the context is made current on the calling thread.
  void render(const SceneFrame& frame, const Camera& camera, int width, int height,
              const DrawOptions& options, Image* out);
  Image render(const SceneFrame& frame, const Camera& camera, int width, int height,
               const DrawOptions& options = {});

  const std::string& gl_renderer() const;  // GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
  const std::string& gl_version() const;
  // The colour each path is drawn in, and the robot's main colour (its largest shape, after
  // the kRobot substitution): distinct from both paths by construction.
  Eigen::Vector3f robot_colour() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Points the top view must show for a frame: both paths, the robot's links and the boxes' footprints.
std::vector<Eigen::Vector2d> scene_points(const SceneFrame& frame);

}  // namespace trackbench::render
