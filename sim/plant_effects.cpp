#include "sim/plant_effects.h"

#include <cmath>

#include "core/kinematics.h"

namespace trackbench {

SensedPlant::SensedPlant(std::unique_ptr<Plant> inner, const Scenario& scenario)
    : inner_(std::move(inner)),
      queue_(static_cast<std::size_t>(scenario.plant.latency_ticks),
             {std::vector<InputPiece>{InputPiece{scenario.period_s, MotorInputs{}}}, WheelSpeeds{}}),
      period_s_(scenario.period_s),
      counts_per_rev_(scenario.plant.encoder_counts_per_rev),
      odometry_(scenario.plant.odometry),
      nominal_(scenario.wheels.geometry) {
  measured_ = inner_->measure();
  true_speeds_ = measured_.wheel_speeds;
  if (counts_per_rev_ > 0) measured_.wheel_speeds = WheelSpeeds{};  // no count has passed yet
  measured_.has_odometry = odometry_;
  measured_.odometry = scenario.initial_pose;
}

PlantReport SensedPlant::advance(const MotorInputs& u, const WheelSpeeds& desired) {
  return run_oldest({InputPiece{period_s_, u}}, desired);
}

PlantReport SensedPlant::advance_pieces(const std::vector<InputPiece>& pieces, const WheelSpeeds& desired) {
  return run_oldest(pieces, desired);
}

PlantReport SensedPlant::run_oldest(std::vector<InputPiece> pieces, const WheelSpeeds& desired) {
  queue_.emplace_back(std::move(pieces), desired);
  const auto [delayed, delayed_desired] = std::move(queue_.front());
  queue_.pop_front();
  const PlantReport report = delayed.size() == 1 ? inner_->advance(delayed.front().u, delayed_desired)
                                                 : inner_->advance_pieces(delayed, delayed_desired);
  sense();
  return report;
}

void SensedPlant::sense() {
  const PlantMeasurement truth = inner_->measure();
  // The wheel angle over the period by the trapezoid rule on the speeds at its two ends: exact
  // for the kinematic plant (its wheel speed ramps linearly across the substeps, to within one
  // substep's hold) and within the joint's small ripple for Bullet's.
  const double turn_left = 0.5 * (true_speeds_.left + truth.wheel_speeds.left) * period_s_;
  const double turn_right = 0.5 * (true_speeds_.right + truth.wheel_speeds.right) * period_s_;
  true_speeds_ = truth.wheel_speeds;
  angle_left_ += turn_left;
  angle_right_ += turn_right;
  WheelSpeeds measured = truth.wheel_speeds;
  double seen_left = turn_left, seen_right = turn_right;  // wheel turns the robot knows of [rad]
  if (counts_per_rev_ > 0) {
    // An incremental encoder: whole counts of 2 pi / N of the accumulated angle (floor: a count
    // is made when an edge is crossed), the speed their difference over the period.
    const double count_rad = 2.0 * M_PI / counts_per_rev_;
    const auto counts_left = static_cast<std::int64_t>(std::floor(angle_left_ / count_rad));
    const auto counts_right = static_cast<std::int64_t>(std::floor(angle_right_ / count_rad));
    seen_left = static_cast<double>(counts_left - counts_left_) * count_rad;
    seen_right = static_cast<double>(counts_right - counts_right_) * count_rad;
    counts_left_ = counts_left;
    counts_right_ = counts_right;
    measured = WheelSpeeds{seen_left / period_s_, seen_right / period_s_};
  }
  const Pose2 odometry = measured_.odometry;
  measured_ = truth;
  measured_.wheel_speeds = measured;
  measured_.has_odometry = odometry_;
  // Dead reckoning with the nominal geometry (paper eqs 14, 15), an exact arc per period.
  measured_.odometry = odometry_ ? integrate_unicycle(odometry, forward_kinematics(nominal_, {seen_left / period_s_, seen_right / period_s_}), period_s_)
                                 : odometry;
}

}  // namespace trackbench
