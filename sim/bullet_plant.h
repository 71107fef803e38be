// The simulated robot: one discrete motor model per wheel driving the Bullet world's wheel
// joints (the coupling is described in docs/physics.md).
#pragma once

#include <memory>

#include "core/motor_model.h"
#include "core/plant.h"
#include "sim/scenario.h"
#include "sim/world.h"

namespace trackbench {

class BulletPlant final : public Plant {
 public:
  explicit BulletPlant(const Scenario& scenario);

  PlantMeasurement measure() override;
  PlantReport advance(const MotorInputs& u, const WheelSpeeds& desired) override;
  PlantReport advance_pieces(const std::vector<InputPiece>& pieces, const WheelSpeeds& desired) override;

  const World& world() const { return world_; }
  const MotorModel& left_motor() const { return left_motor_; }
  const MotorModel& right_motor() const { return right_motor_; }
  std::int64_t physics_steps() const { return physics_steps_; }

 private:
  World world_;
  MotorModel left_motor_, right_motor_;
  Scenario::Push push_;
  int substeps_;
  double max_torque_Nm_;
  std::int64_t physics_steps_ = 0;
};

}  // namespace trackbench
