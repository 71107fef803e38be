#include "controllers/regulated_pure_pursuit.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "controllers/frame_error.h"
#include "controllers/horizon.h"
#include "core/kinematics.h"

namespace trackbench {

double rpp_lookahead_distance(double measured_speed_mps, const RegulatedPurePursuitParams& p) {
  if (!p.use_velocity_scaled_lookahead_dist) return p.lookahead_dist;
  return std::clamp(std::abs(measured_speed_mps) * p.lookahead_time, p.min_lookahead_dist, p.max_lookahead_dist);
}

RppLookahead rpp_lookahead_point(const Pose2& robot, const std::vector<Pose2>& path, int first, double L,
                                 bool interpolate) {
  const int n = static_cast<int>(path.size());
  for (int i = std::max(first, 0); i < n; ++i) {
    const double dx = path[i].x - robot.x, dy = path[i].y - robot.y;
    if (std::hypot(dx, dy) < L) continue;
    if (!interpolate || i == first) return {path[i].x, path[i].y, i};
    // Segment p -> q with p inside the circle and q on or outside it: the s in [0, 1] with
    // |p + s (q - p) - robot| = L is the larger root of a s^2 + b s + c = 0 (c < 0 <= a + b + c).
    const double px = path[i - 1].x - robot.x, py = path[i - 1].y - robot.y;
    const double qx = path[i].x - path[i - 1].x, qy = path[i].y - path[i - 1].y;
    const double a = qx * qx + qy * qy;
    const double b = 2.0 * (px * qx + py * qy);
    const double c = px * px + py * py - L * L;
    const double s = a > 0.0 ? std::clamp((-b + std::sqrt(std::max(b * b - 4.0 * a * c, 0.0))) / (2.0 * a), 0.0, 1.0)
                             : 1.0;
    return {path[i - 1].x + s * qx, path[i - 1].y + s * qy, i};
  }
  if (n == 0) return {robot.x, robot.y, 0};
  return {path[n - 1].x, path[n - 1].y, n - 1};
}

double rpp_curvature(const Pose2& robot, double x, double y) {
  const RobotFrameError g = robot_frame_error(robot, Pose2{x, y, 0.0});
  const double d2 = g.ex * g.ex + g.ey * g.ey;
  return d2 > 0.001 ? 2.0 * g.ey / d2 : 0.0;  // Nav2's 0.001 m^2: no direction from a point that close
}

double rpp_curvature_regulated_speed(double v_des, double curvature, const RegulatedPurePursuitParams& p) {
  double v = v_des;
  if (p.use_regulated_linear_velocity_scaling) {
    const double radius = curvature == 0.0 ? std::numeric_limits<double>::infinity() : 1.0 / std::abs(curvature);
    if (radius < p.regulated_linear_scaling_min_radius) v = v_des * radius / p.regulated_linear_scaling_min_radius;
  }
  // Nav2: max(v, min_speed), then clamped to the desired speed.
  return std::min(std::max(v, p.regulated_linear_scaling_min_speed), v_des);
}

double rpp_approach_regulated_speed(double v, double remaining_path_m, double distance_to_end_m,
                                    const RegulatedPurePursuitParams& p) {
  if (!(remaining_path_m < p.approach_velocity_scaling_dist)) return v;
  const double approach = std::max(v * distance_to_end_m / p.approach_velocity_scaling_dist, p.min_approach_linear_velocity);
  return std::min(v, approach);
}

double rpp_rotate_to_heading_omega(double angle_rad, double measured_omega, double period_s,
                                   const RegulatedPurePursuitParams& p) {
  const double sign = angle_rad > 0.0 ? 1.0 : -1.0;
  double w = sign * p.rotate_to_heading_angular_vel;
  const double dw = p.max_angular_accel * period_s;
  w = std::clamp(w, measured_omega - dw, measured_omega + dw);
  // At most the speed from which max_angular_accel stops the turn at the heading: w^2 = 2 a |angle|.
  const double w_stop = std::sqrt(2.0 * p.max_angular_accel * std::abs(angle_rad));
  if (std::abs(w) > w_stop) w = sign * w_stop;
  return w;
}

double rpp_wheel_limited_speed(double v, double curvature, const ControllerSetup& setup) {
  if (!std::isfinite(setup.max_wheel_speed_radps)) return v;
  const double v_max = setup.geometry.wheel_radius_m * setup.max_wheel_speed_radps /
                       (1.0 + setup.geometry.half_track_m * std::abs(curvature));
  return std::clamp(v, -v_max, v_max);
}

RegulatedPurePursuitController::RegulatedPurePursuitController(const RegulatedPurePursuitParams& p,
                                                               const ControllerSetup& setup)
    : p_(p), setup_(setup), samples_(static_cast<int>(std::ceil(p.path_horizon_s / setup.period_s - 1e-9))) {
  path_.reserve(static_cast<std::size_t>(samples_) + 1);
}

Command RegulatedPurePursuitController::step(const Observation& obs) {
  const std::vector<ReferenceSample> horizon = complete_horizon(obs, samples_, setup_.period_s);
  path_.clear();
  path_.push_back(obs.reference.pose);
  for (const ReferenceSample& s : horizon) path_.push_back(s.pose);

  // Prune before the point closest to the robot (Nav2 prunes its plan so).
  int closest = 0;
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < static_cast<int>(path_.size()); ++i) {
    const double d = std::hypot(path_[i].x - obs.pose.x, path_[i].y - obs.pose.y);
    if (d < best) best = d, closest = i;
  }

  const Twist2 measured = forward_kinematics(setup_.geometry, obs.wheel_speeds);
  Decision& d = last_;
  d.lookahead_m = rpp_lookahead_distance(measured.v, p_);
  d.point = rpp_lookahead_point(obs.pose, path_, closest, d.lookahead_m, p_.use_interpolation);
  d.curvature = rpp_curvature(obs.pose, d.point.x, d.point.y);

  const RobotFrameError e = robot_frame_error(obs.pose, obs.reference.pose);
  d.v_des = std::clamp(obs.reference.twist.v * std::cos(e.etheta) + p_.k_v * e.ex, 0.0, p_.desired_linear_vel);

  const RobotFrameError carrot = robot_frame_error(obs.pose, Pose2{d.point.x, d.point.y, 0.0});
  const double angle_to_path = std::atan2(carrot.ey, carrot.ex);
  d.rotating = p_.use_rotate_to_heading && std::abs(angle_to_path) > p_.rotate_to_heading_min_angle;
  if (d.rotating) {
    double w = rpp_rotate_to_heading_omega(angle_to_path, measured.omega, setup_.period_s, p_);
    if (std::isfinite(setup_.max_wheel_speed_radps)) {
      const double w_max = setup_.geometry.wheel_radius_m * setup_.max_wheel_speed_radps / setup_.geometry.half_track_m;
      w = std::clamp(w, -w_max, w_max);
    }
    return Command::from_twist({0.0, w});
  }

  double remaining = 0.0;
  for (std::size_t i = static_cast<std::size_t>(closest) + 1; i < path_.size(); ++i)
    remaining += std::hypot(path_[i].x - path_[i - 1].x, path_[i].y - path_[i - 1].y);
  const double to_end = std::hypot(path_.back().x - obs.pose.x, path_.back().y - obs.pose.y);

  double v = rpp_curvature_regulated_speed(d.v_des, d.curvature, p_);
  v = rpp_approach_regulated_speed(v, remaining, to_end, p_);
  v = rpp_wheel_limited_speed(v, d.curvature, setup_);
  return Command::from_twist({v, d.curvature * v});
}

ControllerEntry regulated_pure_pursuit_entry() {
  const RegulatedPurePursuitParams def;
  ControllerEntry e;
  e.name = "regulated_pure_pursuit";
  e.summary = "Nav2's Regulated Pure Pursuit on the reference's horizon as the path, speed from the timed reference";
  e.params = {
      ParamSpec::number("desired_linear_vel", def.desired_linear_vel, "m/s",
                        "cap on the speed (Nav2: the speed itself; here the timed reference sets it)")
          .greater_than(0),
      ParamSpec::number("k_v", def.k_v, "1/s",
                        "speed correction per metre of along-track error: keeps the robot level with the timed "
                        "reference (not in Nav2)")
          .at_least(0),
      ParamSpec::number("path_horizon_s", def.path_horizon_s, "s",
                        "how much of the reference ahead forms the path; shorter than the time a self-crossing "
                        "path takes to return (not in Nav2)")
          .greater_than(0)
          .at_most(100),
      ParamSpec::number("lookahead_dist", def.lookahead_dist, "m",
                        "look-ahead distance when use_velocity_scaled_lookahead_dist is false")
          .greater_than(0),
      ParamSpec::number("min_lookahead_dist", def.min_lookahead_dist, "m", "lower clamp of the velocity-scaled look-ahead")
          .greater_than(0),
      ParamSpec::number("max_lookahead_dist", def.max_lookahead_dist, "m",
                        "upper clamp of the velocity-scaled look-ahead; at least min_lookahead_dist")
          .greater_than(0),
      ParamSpec::number("lookahead_time", def.lookahead_time, "s",
                        "look-ahead distance = measured speed * lookahead_time (then clamped)")
          .greater_than(0),
      ParamSpec::boolean("use_velocity_scaled_lookahead_dist", def.use_velocity_scaled_lookahead_dist,
                         "scale the look-ahead with the measured speed (Nav2 default: false)"),
      ParamSpec::boolean("use_interpolation", def.use_interpolation,
                         "the look-ahead point where the circle of radius L cuts the path, not the first sample beyond"),
      ParamSpec::boolean("use_regulated_linear_velocity_scaling", def.use_regulated_linear_velocity_scaling,
                         "slow down on arcs tighter than regulated_linear_scaling_min_radius"),
      ParamSpec::number("regulated_linear_scaling_min_radius", def.regulated_linear_scaling_min_radius, "m",
                        "turning radius below which the speed is scaled by radius / this")
          .greater_than(0),
      ParamSpec::number("regulated_linear_scaling_min_speed", def.regulated_linear_scaling_min_speed, "m/s",
                        "the curvature regulation never slows below this (nor raises the speed above v_des)")
          .at_least(0),
      ParamSpec::number("approach_velocity_scaling_dist", def.approach_velocity_scaling_dist, "m",
                        "slow down when less path than this is left (the reference stops within path_horizon_s)")
          .greater_than(0),
      ParamSpec::number("min_approach_linear_velocity", def.min_approach_linear_velocity, "m/s",
                        "the approach regulation never slows below this (nor above the regulated speed)")
          .at_least(0),
      ParamSpec::boolean("use_rotate_to_heading", def.use_rotate_to_heading,
                         "turn in place while the look-ahead point is more than rotate_to_heading_min_angle off"),
      ParamSpec::number("rotate_to_heading_min_angle", def.rotate_to_heading_min_angle, "rad",
                        "bearing of the look-ahead point beyond which the robot turns in place")
          .greater_than(0)
          .at_most(M_PI),
      ParamSpec::number("rotate_to_heading_angular_vel", def.rotate_to_heading_angular_vel, "rad/s",
                        "yaw rate of the turn in place")
          .greater_than(0),
      ParamSpec::number("max_angular_accel", def.max_angular_accel, "rad/s^2",
                        "yaw acceleration limit of the turn in place")
          .greater_than(0),
  };
  e.check = [](const ParamSet& p) -> std::string {
    if (p.number("max_lookahead_dist") < p.number("min_lookahead_dist"))
      return "max_lookahead_dist: must be at least min_lookahead_dist (" + format_value(p.number("max_lookahead_dist")) +
             " < " + format_value(p.number("min_lookahead_dist")) + ")";
    return "";
  };
  e.create = [](const ParamSet& p, const ControllerSetup& setup) -> std::unique_ptr<Controller> {
    RegulatedPurePursuitParams r;
    r.desired_linear_vel = p.number("desired_linear_vel");
    r.k_v = p.number("k_v");
    r.path_horizon_s = p.number("path_horizon_s");
    r.lookahead_dist = p.number("lookahead_dist");
    r.min_lookahead_dist = p.number("min_lookahead_dist");
    r.max_lookahead_dist = p.number("max_lookahead_dist");
    r.lookahead_time = p.number("lookahead_time");
    r.use_velocity_scaled_lookahead_dist = p.boolean("use_velocity_scaled_lookahead_dist");
    r.use_interpolation = p.boolean("use_interpolation");
    r.use_regulated_linear_velocity_scaling = p.boolean("use_regulated_linear_velocity_scaling");
    r.regulated_linear_scaling_min_radius = p.number("regulated_linear_scaling_min_radius");
    r.regulated_linear_scaling_min_speed = p.number("regulated_linear_scaling_min_speed");
    r.approach_velocity_scaling_dist = p.number("approach_velocity_scaling_dist");
    r.min_approach_linear_velocity = p.number("min_approach_linear_velocity");
    r.use_rotate_to_heading = p.boolean("use_rotate_to_heading");
    r.rotate_to_heading_min_angle = p.number("rotate_to_heading_min_angle");
    r.rotate_to_heading_angular_vel = p.number("rotate_to_heading_angular_vel");
    r.max_angular_accel = p.number("max_angular_accel");
    return std::make_unique<RegulatedPurePursuitController>(r, setup);
  };
  return e;
}

}  // namespace trackbench
