// Frames of a run: turns the robot's URDF visuals and the Bullet world's link poses into the
// renderer's plain scene values, and feeds render::RunRecorder. It only reads the simulation,
// so a run with frames is the same simulation as one without (a test compares the logs).
#pragma once

#include <memory>
#include <string>

#include "render/recorder.h"
#include "sim/simulation.h"

namespace trackbench {

// The robot's appearance from its URDF visuals.
render::RobotVisual robot_visual(const RobotModel& model);

class RunFrames {
 public:
  RunFrames(const Scenario& scenario, const Trajectory& trajectory, const std::string& out_dir);
  // Renders frame 0, of the world before the first tick.
  void start(const Simulation& sim);
  // Called after every tick; renders when a frame is due.
  void after_tick(const Simulation& sim, const TickRecord& rec);
  // Writes trajectory.png (and run.mp4 if asked); returns the number of frames written.
  render::RecorderSummary finish(const Simulation& sim);

 private:
  render::SceneFrame frame_of(const Simulation& sim, double t_s) const;
  std::unique_ptr<render::RunRecorder> recorder_;
  std::vector<Eigen::Vector2d> driven_;
  std::vector<double> driven_t_;  // [s] of each driven_ point
  render::GroundVisual ground_;   // the scenario's floor, the same in every frame
};

// The floor as the renderer draws it: the plane's gradient, and each box's pose and footprint.
render::GroundVisual ground_visual(const Ground& ground);

}  // namespace trackbench
