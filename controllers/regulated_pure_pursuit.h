// regulated_pure_pursuit: the rules of Nav2's Regulated Pure Pursuit controller
// (nav2_regulated_pure_pursuit_controller; S. Macenski, S. Singh, F. Martin, J. Gines, "Regulated
// Pure Pursuit for Robot Path Tracking", Autonomous Robots, 2023), written for trackbench's timed
// reference. The parameter names are Nav2's; docs/controllers.md lists Nav2's defaults beside ours.
//
// Nav2 follows a path at a desired speed. A trackbench reference is a trajectory in time, so:
//   * the path is the reference at t followed by the horizon samples (one per control period,
//     path_horizon_s long: complete_horizon), pruned before the sample closest to the robot as
//     Nav2 prunes its plan. The closest-point search covers the whole horizon, so the horizon must
//     be shorter than the time a self-crossing path (figure eight) takes to come back;
//   * the desired speed is not a constant but the timed reference's own, with an along-track
//     correction so that the robot stays level with the reference:
//         v_des = clamp(v_r cos(e_theta) + k_v e_x, 0, desired_linear_vel)
//     (e_x, e_theta: the robot-frame error to the reference at t, frame_error.h). Nav2's
//     desired_linear_vel stays as the cap. Every Nav2 regulation then acts on v_des in Nav2's order.
// The rules (each a function below, each tested against its formula):
//   1. lookahead distance L = clamp(|v_meas| lookahead_time, min_lookahead_dist, max_lookahead_dist)
//      with use_velocity_scaled_lookahead_dist, else lookahead_dist; v_meas from the wheel speeds;
//   2. the lookahead point: the first path point at least L from the robot; with use_interpolation
//      the point of the segment before it where the circle of radius L about the robot cuts it;
//      the path's last point when the whole path is within L;
//   3. curvature kappa = 2 y / d^2, (x, y) the point in the robot frame, d its distance (0 when
//      d^2 <= 0.001 m^2, as Nav2);
//   4. curvature regulation: v = v_des R / R_min when the turning radius R = 1/|kappa| is below
//      R_min = regulated_linear_scaling_min_radius, never below regulated_linear_scaling_min_speed
//      (nor above v_des);
//   5. approach regulation: when the path left (from the closest point to the end) is shorter than
//      approach_velocity_scaling_dist, v <= max(v d_end / approach_velocity_scaling_dist,
//      min_approach_linear_velocity), d_end the straight distance to the path's end. On a timed
//      reference the path ends where the horizon ends, so this acts only when the reference will
//      have travelled less than approach_velocity_scaling_dist in path_horizon_s (it slows or stops);
//   6. omega = kappa v;
//   7. rotate to heading: when |atan2(y, x)| of the lookahead point exceeds rotate_to_heading_min_angle,
//      v = 0 and omega = sign rotate_to_heading_angular_vel, limited by max_angular_accel from the
//      measured yaw rate and by sqrt(2 max_angular_accel |angle|) so as not to overshoot.
// Not carried over: Nav2's collision checking and cost regulation (there is no costmap), reversing,
// the final rotation to the goal heading (a trajectory has no goal pose).
// Wheel limit: when ControllerSetup::max_wheel_speed_radps is finite, v is lowered (omega with it,
// kappa kept) so that |v| + b |omega| <= r max_wheel_speed_radps, and a rotation in place is held
// to |omega| <= r max_wheel_speed_radps / b: the loop's clamp would otherwise bend the arc.
#pragma once

#include <vector>

#include "controllers/controller.h"

namespace trackbench {

struct RegulatedPurePursuitParams {
  double desired_linear_vel = 0.5;  // [m/s] cap on v_des
  double k_v = 1.0;                 // [1/s] along-track gain (ours: a timed reference)
  double path_horizon_s = 10.0;     // [s] how much of the reference forms the path (ours)
  double lookahead_dist = 0.6;      // [m]
  double min_lookahead_dist = 0.3;  // [m]
  double max_lookahead_dist = 0.9;  // [m]
  double lookahead_time = 1.5;      // [s]
  bool use_velocity_scaled_lookahead_dist = true;
  bool use_interpolation = true;
  bool use_regulated_linear_velocity_scaling = true;
  double regulated_linear_scaling_min_radius = 0.9;  // [m]
  double regulated_linear_scaling_min_speed = 0.25;  // [m/s]
  double approach_velocity_scaling_dist = 0.6;       // [m]
  double min_approach_linear_velocity = 0.05;        // [m/s]
  bool use_rotate_to_heading = true;
  double rotate_to_heading_min_angle = 0.785;    // [rad]
  double rotate_to_heading_angular_vel = 1.8;    // [rad/s]
  double max_angular_accel = 3.2;                // [rad/s^2]
};

// Rule 1.
double rpp_lookahead_distance(double measured_speed_mps, const RegulatedPurePursuitParams& p);

struct RppLookahead {
  double x = 0.0, y = 0.0;  // world frame [m]
  int index = 0;            // the path point at or beyond L (the segment's end when interpolated)
};
// Rule 2 on path[first..]: `first` is the pruned start (the point closest to the robot).
RppLookahead rpp_lookahead_point(const Pose2& robot, const std::vector<Pose2>& path, int first, double L,
                                 bool interpolate);

// Rule 3: the point (x, y) in the world frame, seen from the robot.
double rpp_curvature(const Pose2& robot, double x, double y);

// Rule 4: v_des regulated by the curvature.
double rpp_curvature_regulated_speed(double v_des, double curvature, const RegulatedPurePursuitParams& p);

// Rule 5: v after the approach regulation, given the path length left and the distance to its end.
double rpp_approach_regulated_speed(double v, double remaining_path_m, double distance_to_end_m,
                                    const RegulatedPurePursuitParams& p);

// Rule 7: the yaw rate of a rotation towards `angle_rad`, from the measured yaw rate, over one period.
double rpp_rotate_to_heading_omega(double angle_rad, double measured_omega, double period_s,
                                   const RegulatedPurePursuitParams& p);

// The wheel limit: v scaled so that |v| + b |kappa v| <= r w_max (inf: unchanged).
double rpp_wheel_limited_speed(double v, double curvature, const ControllerSetup& setup);

class RegulatedPurePursuitController final : public Controller {
 public:
  RegulatedPurePursuitController(const RegulatedPurePursuitParams& p, const ControllerSetup& setup);
  Command step(const Observation& obs) override;
  int preview_samples() const override { return samples_; }

  // What the last step decided, for tests.
  struct Decision {
    double lookahead_m = 0.0;
    RppLookahead point;
    double curvature = 0.0;
    double v_des = 0.0;
    bool rotating = false;
  };
  const Decision& last_decision() const { return last_; }

 private:
  RegulatedPurePursuitParams p_;
  ControllerSetup setup_;
  int samples_;
  std::vector<Pose2> path_;
  Decision last_;
};

ControllerEntry regulated_pure_pursuit_entry();

}  // namespace trackbench
