// Reference trajectories: analytic position, heading, v_r and omega_r at any time.
#pragma once

#include <functional>
#include <memory>
#include <string>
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
};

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

}  // namespace trackbench
