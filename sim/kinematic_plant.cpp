#include "sim/kinematic_plant.h"

#include "core/kinematics.h"
#include "sim/wheel_motors.h"

namespace trackbench {

KinematicPlant::KinematicPlant(const Scenario& scenario)
    : left_motor_(plant_left_motor(scenario)),
      right_motor_(plant_right_motor(scenario)),
      left_radius_m_(scenario.plant.left_wheel_radius_m > 0 ? scenario.plant.left_wheel_radius_m
                                                            : scenario.wheels.geometry.wheel_radius_m),
      right_radius_m_(scenario.plant.right_wheel_radius_m > 0 ? scenario.plant.right_wheel_radius_m
                                                              : scenario.wheels.geometry.wheel_radius_m),
      half_track_m_(scenario.plant.half_track_m > 0 ? scenario.plant.half_track_m : scenario.wheels.geometry.half_track_m),
      substeps_(scenario.substeps),
      dt_s_(scenario.period_s / scenario.substeps),
      pose_(scenario.initial_pose) {}

PlantMeasurement KinematicPlant::measure() {
  PlantMeasurement m;
  m.pose = pose_;
  m.wheel_speeds = speeds_;
  return m;
}

PlantReport KinematicPlant::advance(const MotorInputs& u, const WheelSpeeds& desired) {
  return advance_pieces({InputPiece{left_motor_.params().Ts_s, u}}, desired);
}

PlantReport KinematicPlant::advance_pieces(const std::vector<InputPiece>& pieces, const WheelSpeeds&) {
  const PeriodSpeeds speeds = advance_wheel_motors(left_motor_, right_motor_, pieces);
  const double left_from = speeds.from.left, right_from = speeds.from.right;
  const double left_to = speeds.to.left, right_to = speeds.to.right;
  for (int j = 1; j <= substeps_; ++j) {
    const double blend = static_cast<double>(j) / substeps_;
    speeds_ = {left_from + blend * (left_to - left_from), right_from + blend * (right_to - right_from)};
    // Paper eqs 14, 15 with each wheel's own radius: v = (rr wr + rl wl) / 2, omega = (rr wr - rl wl) / 2b.
    const double right_rim = right_radius_m_ * speeds_.right, left_rim = left_radius_m_ * speeds_.left;
    const Twist2 twist{(right_rim + left_rim) / 2.0, (right_rim - left_rim) / (2.0 * half_track_m_)};
    pose_ = integrate_unicycle(pose_, twist, dt_s_);
  }
  substeps_done_ += substeps_;
  return PlantReport{};
}

}  // namespace trackbench
