// The plant of a plant_on_board run: the real robot behind the board (or the emulator's motor
// model). advance() sends the tick's WHEEL_COMMAND through BoardBridge::exchange (which paces the
// tick) and keeps the newest ENCODER reading; measure() returns it. To the loop it is one more
// trackbench::Plant, so the tick reads the same for a simulated and a real robot.
//
// Pose: the board's odometry, placed in the scenario's world frame by its first reading (the
// robot is put down at the scenario's initial pose; the board's odometry may start anywhere).
// A board without odometry (NaN pose) gives has_pose = false: the pose the controller sees is
// then the testbed's dead reckoning from the encoder counts (wheel speeds when counts_per_rev is
// 0), and the log leaves the pose columns blank because nothing measured it.
#pragma once

#include <cstdint>
#include <optional>

#include "core/plant.h"
#include "hil/bridge.h"

namespace trackbench::hil {

// `pose` (the board's odometry) relative to `origin` (its first reading), placed at `start`:
// start * origin^-1 * pose, as rigid transforms of the plane.
Pose2 rebase_pose(const Pose2& start, const Pose2& origin, const Pose2& pose);

// Wheel angle travelled between two readings of a 32-bit counter [rad]; the unsigned
// difference is right across a wrap as long as less than 2^31 counts passed between them.
double counts_to_angle_rad(std::int32_t from, std::int32_t to, std::uint32_t counts_per_rev);

class RemotePlant final : public Plant {
 public:
  // `bridge` must be armed before wait_first_reading() and outlive this object.
  RemotePlant(BoardBridge& bridge, const DiffDriveGeometry& geometry, double period_s,
              const Pose2& start_pose);

  // Sends zero commands (one per paced tick) until the first ENCODER arrives, so the first
  // measure() is a real one. Bounded: the watchdog trips timeout_s after the ARM if no reading
  // comes. Returns false then (the fault is latched).
  bool wait_first_reading();

  PlantMeasurement measure() override { return measurement_; }
  // u or `desired` per hil.plant_command; torque is unknown on real hardware (0).
  PlantReport advance(const MotorInputs& u, const WheelSpeeds& desired) override;

  const PlantTick& last_tick() const { return last_; }
  std::uint64_t readings() const { return readings_; }

 private:
  void take(const EncoderMessage& e);

  BoardBridge& bridge_;
  DiffDriveGeometry geometry_;
  double period_s_;
  Pose2 start_pose_;
  PlantMeasurement measurement_;
  PlantTick last_;
  std::optional<EncoderMessage> previous_;  // the reading before, for dead reckoning
  std::optional<Pose2> odometry_origin_;
  std::uint64_t readings_ = 0;
};

}  // namespace trackbench::hil
