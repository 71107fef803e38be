// What lies between the simulated robot and the controller on a real one (scenario `plant:`):
// a command latency, wheel encoders and dead-reckoned odometry. A Plant around the simulated
// plant, so the loop's tick is the same with or without them; Simulation adds it only when one of
// them is on, so a scenario without them runs the plant directly, bit for bit as before.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <utility>
#include <vector>

#include "core/plant.h"
#include "sim/scenario.h"

namespace trackbench {

class SensedPlant final : public Plant {
 public:
  SensedPlant(std::unique_ptr<Plant> inner, const Scenario& scenario);

  // The last measurement: the true pose, the measured wheel speeds (encoder counts over the last
  // period when plant.encoder_counts_per_rev > 0) and, with plant.odometry, the dead-reckoned
  // pose. Calling it again returns the same (the sensors advance with the plant).
  PlantMeasurement measure() override { return measured_; }
  // Queues u behind plant.latency_ticks earlier inputs (zeros at the start) and runs the inner
  // plant one period on the oldest; then reads the sensors.
  PlantReport advance(const MotorInputs& u, const WheelSpeeds& desired) override;
  // The same with the period's inputs in pieces (control.compute_delay): the pieces are queued
  // whole, so a latency delays a late command's switch by whole periods.
  PlantReport advance_pieces(const std::vector<InputPiece>& pieces, const WheelSpeeds& desired) override;

  Plant& inner() { return *inner_; }

 private:
  void sense();
  PlantReport run_oldest(std::vector<InputPiece> pieces, const WheelSpeeds& desired);

  std::unique_ptr<Plant> inner_;
  std::deque<std::pair<std::vector<InputPiece>, WheelSpeeds>> queue_;  // latency_ticks entries
  double period_s_;
  int counts_per_rev_;
  bool odometry_;
  DiffDriveGeometry nominal_;  // what the robot believes its geometry is
  WheelSpeeds true_speeds_;    // at the last measurement [rad/s]
  double angle_left_ = 0.0, angle_right_ = 0.0;  // true wheel angles [rad]
  std::int64_t counts_left_ = 0, counts_right_ = 0;
  PlantMeasurement measured_;
};

}  // namespace trackbench
