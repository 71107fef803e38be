// The two wheel motors of a simulated plant over one control period: the speeds each makes, from
// y(k) to y(k+1), which the plant's substeps then follow (sim/bullet_plant.h, kinematic_plant.h).
#pragma once

#include <utility>
#include <vector>

#include "core/motor_model.h"
#include "core/plant.h"

namespace trackbench {

struct PeriodSpeeds {
  WheelSpeeds from, to;  // y(k) with the period's first input, y(k+1) with its last [rad/s]
};

// One piece (the whole period at one input) is MotorModel::advance, bit for bit; several are
// MotorModel::advance_pieces (a command that takes effect part-way through the period).
inline PeriodSpeeds advance_wheel_motors(MotorModel& left, MotorModel& right, const std::vector<InputPiece>& pieces) {
  const MotorInputs& first = pieces.front().u;
  const MotorInputs& last = pieces.back().u;
  PeriodSpeeds s;
  s.from = {left.output(first.left), right.output(first.right)};
  if (pieces.size() == 1) {
    left.advance(first.left);
    right.advance(first.right);
  } else {
    std::vector<std::pair<double, double>> l, r;
    for (const InputPiece& p : pieces) {
      l.emplace_back(p.duration_s, p.u.left);
      r.emplace_back(p.duration_s, p.u.right);
    }
    left.advance_pieces(l);
    right.advance_pieces(r);
  }
  s.to = {left.output(last.left), right.output(last.right)};
  return s;
}

}  // namespace trackbench
