// Reference trajectories: analytic position, heading, v_r and omega_r at any time.
#pragma once

#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/params.h"
#include "core/types.h"

namespace trackbench {

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  virtual ReferenceSample sample(double t_s) const = 0;
  // A characteristic size of the path (a circle's radius), the base of the percentage metrics.
  virtual double size_m() const = 0;

  // The path's geometry, for the cross-track and along-track metrics (docs/outputs.md). The
  // reference passes every point of its path at some time, so a point of the path is named by
  // that time. closest_time returns the time tau at which the reference passes the point of the
  // path closest to (x, y), searched near hint_s (the previous tick's tau): the nearest local
  // minimum of the distance, so at a crossing of the path (the figure eight's centre) the
  // projection stays on the branch it was on instead of jumping half a lap. Circle and line are
  // exact (the line is taken as infinite, so tau < 0 behind its start); the others use
  // local_closest_time with a window of +-path_time_scale_s() / 8.
  virtual double closest_time(double x_m, double y_m, double hint_s) const;
  // Signed arc length [m] the reference travels from t0_s to t1_s (negative when t1_s < t0_s):
  // the integral of twist.v, exact for circle and line, else composite Gauss-Legendre.
  virtual double arc_length(double t0_s, double t1_s) const;
  // The time over which the path's shape changes (one lap for a closed path): sets the search
  // window and the quadrature's step.
  virtual double path_time_scale_s() const { return 10.0; }
  // When the reference arrives at the end of its path and stops there (a route); infinity for the
  // paths it drives for ever.
  virtual double end_time_s() const { return std::numeric_limits<double>::infinity(); }
};

// The local minimum of the distance from (x, y) to the path, by the time the reference passes it:
// 17 samples over [hint - half_window, hint + half_window] (the window moves, up to 8 times, while
// the best sample is at its edge), then the root of d/dtau |c(tau) - p|^2 / 2 = (c - p) . c' (c'
// from the sample's speed and heading) between the best sample's neighbours, by regula falsi
// (Illinois) to 1e-10 s. Returns the best sample when no sign change brackets a root.
double local_closest_time(const Trajectory& path, double x_m, double y_m, double hint_s, double half_window_s);

// One kind of trajectory, created by name (`reference.type`) from its validated parameters.
struct TrajectoryEntry {
  std::string name;
  std::string summary;
  std::vector<ParamSpec> params;
  ParamSetCheck check;  // may be empty
  std::function<std::unique_ptr<Trajectory>(const ParamSet&)> create;
};

const std::vector<TrajectoryEntry>& trajectory_registry();
const TrajectoryEntry* find_trajectory(const std::string& name);

// Circle of radius R about `center`, one lap per `period`: the reference point is at
// center + R (cos phi, sin phi), phi = start_phase + dir 2 pi t / period, heading phi + dir pi/2.
struct CircleParams {
  double radius_m = 1.0;
  double center_x_m = 0.0;
  double center_y_m = 0.0;
  double period_s = 200.0;
  int direction = +1;  // +1 counter-clockwise, -1 clockwise
  double start_phase_rad = 0.0;
};
std::unique_ptr<Trajectory> make_circle(const CircleParams& p);

// Straight line from `start` along `heading` at constant `speed`.
struct LineParams {
  double start_x_m = 0.0;
  double start_y_m = 0.0;
  double heading_rad = 0.0;
  double speed_mps = 0.1;
};
std::unique_ptr<Trajectory> make_line(const LineParams& p);

// Figure eight on the lemniscate of Gerono, in its own frame
//     x = a sin(phi),  y = (a / 2) sin(2 phi),  phi = start_phase + dir 2 pi t / period,
// rotated by `rotation` and moved to `center`. It passes through the centre heading along the
// +x axis of its frame (for dir = +1, phase 0) and never stops: |d(x, y)/dphi| >= a / 2.
struct FigureEightParams {
  double half_width_m = 1.0;  // a: the lobes span [-a, a] along the frame's x, [-a/2, a/2] along y
  double center_x_m = 0.0;
  double center_y_m = 0.0;
  double rotation_rad = 0.0;
  double period_s = 200.0;
  int direction = +1;
  double start_phase_rad = 0.0;
};
std::unique_ptr<Trajectory> make_figure_eight(const FigureEightParams& p);

// A smooth closed path through waypoints: a periodic cubic spline (C2) in each coordinate,
// parameterised by chord length, traversed at a constant rate in that parameter (one lap per
// period), so the speed is close to, but not exactly, perimeter / period. Heading and yaw rate
// come from the analytic derivatives. Throws std::invalid_argument for fewer than 3 waypoints or
// two consecutive (cyclically) coincident ones.
struct WaypointsParams {
  std::vector<std::pair<double, double>> points_m;  // (x, y), the path closes from last to first
  double period_s = 200.0;
  double size_m = 0.0;  // base of the *_pct metrics; 0: half the larger side of the bounding box
};
std::unique_ptr<Trajectory> make_waypoints(const WaypointsParams& p);

}  // namespace trackbench
