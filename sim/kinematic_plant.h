// The fast plant for screening (scenario `plant.model: kinematic`): each wheel's motor model
// drives its wheel directly and the robot moves by the unicycle kinematics of the plant's own
// (possibly mismatched) geometry. No Bullet, no forces: no slip, no torque limit, no pushes, no
// payload. The loader refuses a push or a payload with this plant; docs/physics.md says where it
// agrees with the Bullet plant and where it stops agreeing.
#pragma once

#include <cstdint>

#include "core/motor_model.h"
#include "core/plant.h"
#include "sim/scenario.h"

namespace trackbench {

class KinematicPlant final : public Plant {
 public:
  explicit KinematicPlant(const Scenario& scenario);

  PlantMeasurement measure() override;
  // The motor models advance one sample; the wheel speeds follow y(k) -> y(k+1) in the same
  // substeps as the Bullet plant's joint motors (speed j/n of the way at the end of substep j,
  // held through it), and the pose is integrated exactly (an arc) over each substep. The torque
  // is reported as 0: there are no forces.
  PlantReport advance(const MotorInputs& u, const WheelSpeeds& desired) override;
  PlantReport advance_pieces(const std::vector<InputPiece>& pieces, const WheelSpeeds& desired) override;

  const MotorModel& left_motor() const { return left_motor_; }
  const MotorModel& right_motor() const { return right_motor_; }
  std::int64_t substeps_done() const { return substeps_done_; }

 private:
  MotorModel left_motor_, right_motor_;
  double left_radius_m_, right_radius_m_, half_track_m_;
  int substeps_;
  double dt_s_;  // one substep
  Pose2 pose_;
  WheelSpeeds speeds_;  // [rad/s] during the last substep
  std::int64_t substeps_done_ = 0;
};

}  // namespace trackbench
