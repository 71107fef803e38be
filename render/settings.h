// The scenario's `render:` block: declared once as ParamSpecs (the scenario loader validates
// the YAML against them and reports file:line:key), then turned into a plain RenderSettings.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/params.h"

namespace trackbench::render {

enum class CameraKind {
  kTop,    // orthographic, straight down, fitted to the reference and driven paths
  kChase,  // perspective, behind and above the robot, following its heading
  kFixed,  // perspective, from camera_position towards camera_target
};

const char* to_string(CameraKind kind);

struct RenderSettings {
  bool enabled = false;
  double every_s = 0.1;  // [s] simulated time between frames
  int width = 640;       // [px]
  int height = 480;      // [px]
  CameraKind camera = CameraKind::kTop;
  Eigen::Vector3d camera_position{-3.0, -3.0, 2.5};  // [m] world, fixed camera
  Eigen::Vector3d camera_target{0.0, 0.0, 0.0};      // [m] world, fixed camera
  double fov_deg = 45.0;                             // vertical field of view, perspective cameras
  double chase_distance_m = 1.8;                     // chase camera: behind the robot
  double chase_height_m = 1.0;                       // chase camera: above the ground
  double chase_smoothing_s = 0.5;  // [s] time constant of the chase camera's heading; 0: rigid
  double path_fade_s = 30.0;       // [s] frames fade the driven path older than this; 0: never
  // Anti-aliasing of the frames (trajectory.png is always 2 x 2 supersampled). Off by default: under
  // llvmpipe 2x and 4x both cost about 3x the render time, which breaks 100 frames/s.
  int msaa_samples = 0;
  bool legend = true;                                // swatch + name per path, top left
  bool text = true;  // labels (legend names, run name, time, scale bar, ticks); needs a font
  // Deflate level 0-9 (libdeflate) and PNG row filter, chosen by measurement (bench/render,
  // docs/rendering.md): level 1 without filtering encodes a 640x480 frame in about 1.2 ms of
  // CPU for 13-14 kB; higher levels and the filters cost 1.5-3x the time for files 10-20 %
  // smaller.
  int png_compression = 1;
  std::string png_filter = "none";  // none | sub | up | paeth | adaptive
  int encode_threads = 1;    // PNG encoder threads (the simulation thread renders)
  // llvmpipe rasteriser threads (LP_NUM_THREADS). 0 rasterises in the render thread itself:
  // measured the least CPU per frame (no hand-off) and one thread fewer against the physics.
  int raster_threads = 0;
  int trajectory_width = 1200;   // [px] trajectory.png
  int trajectory_height = 900;   // [px]
  bool video = false;            // run.mp4 from the frames if ffmpeg is on PATH
};

// Specs of the `render:` block, keys relative to the block.
std::vector<ParamSpec> render_param_specs();

// Builds the settings from a ParamSet validated against render_param_specs() (every key
// present). Throws std::invalid_argument for a cross-key problem (a fixed camera whose
// position equals its target), naming the key.
RenderSettings render_settings_from(const ParamSet& params);

// Cross-key rules of the block, in the ParamSetCheck form the loader runs after the per-key
// checks: "camera_target: ..." or an empty string.
std::string check_render_params(const ParamSet& params);

}  // namespace trackbench::render
