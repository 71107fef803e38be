#include "render/settings.h"

#include <stdexcept>

namespace trackbench::render {

const char* to_string(CameraKind kind) {
  switch (kind) {
    case CameraKind::kTop: return "top";
    case CameraKind::kChase: return "chase";
    case CameraKind::kFixed: return "fixed";
  }
  return "?";
}

std::vector<ParamSpec> render_param_specs() {
  const RenderSettings d;
  // Image sizes: 16 px is the smallest image that still shows the robot; 8192 px is beyond
  // what llvmpipe renders in reasonable time and what the default GL_MAX_RENDERBUFFER_SIZE
  // guarantees.
  std::vector<ParamSpec> s;
  s.push_back(ParamSpec::boolean("enabled", d.enabled,
      "Write frames/frame_NNNNNN.png and trajectory.png into the run folder (`--frames` turns it on)."));
  s.push_back(ParamSpec::number("every_s", d.every_s, "s",
      "Simulated time between frames. Small values multiply the encode work: 0.1 s at 640x480 "
      "costs about as much as the physics of a typical run.").greater_than(0.0));
  s.push_back(ParamSpec::integer("width", d.width, "Frame width in pixels.").at_least(16).at_most(8192));
  s.push_back(ParamSpec::integer("height", d.height, "Frame height in pixels.").at_least(16).at_most(8192));
  s.push_back(ParamSpec::string("camera", std::string("top"),
      "top: orthographic from above, the whole path in view; chase: behind and above the robot; "
      "fixed: from camera_position towards camera_target.").one_of({"top", "chase", "fixed"}));
  s.push_back(ParamSpec::number_list("camera_position",
      NumberList{d.camera_position.x(), d.camera_position.y(), d.camera_position.z()}, "m",
      "World position of the fixed camera (x forward, y left, z up).").with_length(3).world_coordinate());
  s.push_back(ParamSpec::number_list("camera_target",
      NumberList{d.camera_target.x(), d.camera_target.y(), d.camera_target.z()}, "m",
      "World point the fixed camera looks at; must differ from camera_position.").with_length(3).world_coordinate());
  s.push_back(ParamSpec::number("fov_deg", d.fov_deg, "deg",
      "Vertical field of view of the chase and fixed cameras.").greater_than(1.0).less_than(170.0));
  s.push_back(ParamSpec::number("chase_distance_m", d.chase_distance_m, "m",
      "How far behind the robot the chase camera sits.").greater_than(0.0).at_most(kMaxWorldCoordinate_m));
  s.push_back(ParamSpec::number("chase_height_m", d.chase_height_m, "m",
      "How high above the ground the chase camera sits.").greater_than(0.0).at_most(kMaxWorldCoordinate_m));
  s.push_back(ParamSpec::number("chase_smoothing_s", d.chase_smoothing_s, "s",
      "Time constant of the chase camera's heading lag: the camera turns after the robot instead "
      "of with it, so sharp turns and heading wobble do not swing the picture. 0: rigidly behind.")
      .at_least(0.0));
  s.push_back(ParamSpec::number("path_fade_s", d.path_fade_s, "s",
      "In the frames, the driven path older than this fades towards the ground colour (75 % at "
      "twice the age), so a long run's latest laps read clearly. 0: never fades. trajectory.png "
      "always shows the whole path in full colour.").at_least(0.0));
  s.push_back(ParamSpec::integer("msaa_samples", d.msaa_samples,
      "Multisample anti-aliasing of the frames (0 or 1: off). 2 or 4 remove the stair-steps on "
      "lines and edges but triple llvmpipe's render time; trajectory.png is always anti-aliased "
      "(2 x 2 supersampled).").at_least(0).at_most(16));
  s.push_back(ParamSpec::boolean("legend", d.legend,
      "Draw the legend, top left: a swatch and a name for the reference (blue), the driven path "
      "(orange, named after the run) and the robot; without text, swatches only."));
  s.push_back(ParamSpec::boolean("text", d.text,
      "Labels from a TrueType font (TRACKBENCH_FONT, else DejaVu Sans from fonts-dejavu-core): "
      "legend names, run name and simulated time, and in the top view a scale bar and axis ticks. "
      "false draws no text and needs no font."));
  s.push_back(ParamSpec::integer("png_compression", d.png_compression,
      "Deflate level (libdeflate) of the PNG frames, 0 (stored, ~920 kB per 640x480 frame) to 9 "
      "(slowest). 1 is the measured sweet spot: about 1.2 ms of CPU per 640x480 frame for 13-14 kB; "
      "6 takes about 1.5x the time for files 10 % smaller.")
      .at_least(0).at_most(9));
  s.push_back(ParamSpec::string("png_filter", d.png_filter,
      "PNG row filter of the frames. none is the fastest on rendered frames (flat colours); up "
      "and adaptive (all five filters tried per row) give files about 20 % smaller for 1.5-3x "
      "the encoding time.")
      .one_of({"none", "sub", "up", "paeth", "adaptive"}));
  s.push_back(ParamSpec::integer("encode_threads", d.encode_threads,
      "Background threads encoding PNG files. More than the free cores only adds contention.")
      .at_least(1).at_most(16));
  s.push_back(ParamSpec::integer("raster_threads", d.raster_threads,
      "llvmpipe rasteriser threads (LP_NUM_THREADS, unless already set in the environment); "
      "they compete with the physics and encoder threads. 0 rasterises in the calling thread.")
      .at_least(0).at_most(16));
  s.push_back(ParamSpec::integer("trajectory_width", d.trajectory_width,
      "Width of trajectory.png in pixels.").at_least(16).at_most(8192));
  s.push_back(ParamSpec::integer("trajectory_height", d.trajectory_height,
      "Height of trajectory.png in pixels.").at_least(16).at_most(8192));
  s.push_back(ParamSpec::boolean("video", d.video,
      "Also write run.mp4 from the frames (needs ffmpeg on PATH; a one-line notice if it is missing)."));
  return s;
}

namespace {
Eigen::Vector3d vec3(const NumberList& v) { return {v.at(0), v.at(1), v.at(2)}; }
int to_int(std::int64_t v) { return static_cast<int>(v); }  // ranges checked by the specs
}  // namespace

std::string check_render_params(const ParamSet& p) {
  if (p.string("camera") == "fixed" &&
      (vec3(p.number_list("camera_position")) - vec3(p.number_list("camera_target"))).norm() < 1e-6)
    return "camera_target: must differ from camera_position (the camera would have no direction)";
  return "";
}

RenderSettings render_settings_from(const ParamSet& p) {
  if (std::string err = check_render_params(p); !err.empty()) throw std::invalid_argument(err);
  RenderSettings s;
  s.enabled = p.boolean("enabled");
  s.every_s = p.number("every_s");
  s.width = to_int(p.integer("width"));
  s.height = to_int(p.integer("height"));
  const std::string& cam = p.string("camera");
  if (cam == "top") s.camera = CameraKind::kTop;
  else if (cam == "chase") s.camera = CameraKind::kChase;
  else if (cam == "fixed") s.camera = CameraKind::kFixed;
  else throw std::invalid_argument("camera: expected one of: top, chase, fixed, got '" + cam + "'");
  s.camera_position = vec3(p.number_list("camera_position"));
  s.camera_target = vec3(p.number_list("camera_target"));
  s.fov_deg = p.number("fov_deg");
  s.chase_distance_m = p.number("chase_distance_m");
  s.chase_height_m = p.number("chase_height_m");
  s.chase_smoothing_s = p.number("chase_smoothing_s");
  s.path_fade_s = p.number("path_fade_s");
  s.msaa_samples = to_int(p.integer("msaa_samples"));
  s.legend = p.boolean("legend");
  s.text = p.boolean("text");
  s.png_compression = to_int(p.integer("png_compression"));
  s.png_filter = p.string("png_filter");
  s.encode_threads = to_int(p.integer("encode_threads"));
  s.raster_threads = to_int(p.integer("raster_threads"));
  s.trajectory_width = to_int(p.integer("trajectory_width"));
  s.trajectory_height = to_int(p.integer("trajectory_height"));
  s.video = p.boolean("video");
  return s;
}

}  // namespace trackbench::render
