// polar: the paper's polar-coordinates law (section III, after Siegwart, Nourbakhsh and
// Scaramuzza, "Introduction to Autonomous Mobile Robots", 2nd ed., 2011, section 3.6.2), used as a
// tracking law: the goal pose is the moving reference point with the reference heading.
#pragma once

#include <string>

#include "controllers/controller.h"

namespace trackbench {

// Eqs 18-20 with the goal frame at the target: (dx, dy) from the robot to the target,
//     rho = sqrt(dx^2 + dy^2),  alpha = wrap(-th + atan2(dy, dx)),
//     beta = wrap(-(th - th_target) - alpha) = wrap(th_target - atan2(dy, dx)),
// i.e. the paper's beta = -theta - alpha with theta measured against the target heading.
// Wrapping to (-pi, pi] keeps beta continuous when the heading passes pi (paper-notes). At
// rho = 0 the bearing is undefined: alpha = 0 and beta = wrap(th_target - th).
struct PolarCoordinates {
  double rho = 0.0;    // [m]
  double alpha = 0.0;  // [rad] bearing of the target relative to the robot heading
  double beta = 0.0;   // [rad]
};
PolarCoordinates polar_coordinates(const Pose2& robot, const Pose2& target);

struct PolarGains {
  double k_rho = 0.2;     // [1/s]   eq 30
  double k_alpha = 0.39;  // [1/s]
  double k_beta = -0.1;   // [1/s]
};

// Siegwart's local stability conditions k_rho > 0, k_beta < 0, k_alpha - k_rho > 0: empty if they
// hold, otherwise "key: reason (values)" naming the key to blame.
std::string siegwart_stability_problem(const PolarGains& g);

// Eqs 22, 23: v = k_rho rho, omega = k_alpha alpha + k_beta beta. With `reverse` and the target
// behind (|alpha| > pi/2) the robot drives backwards: the law is applied to a virtual robot
// facing th + pi that must arrive facing th_target + pi (so the real robot arrives facing
// th_target): alpha' = wrap(alpha - pi), beta' = wrap(beta + pi), v = -k_rho rho, and omega is
// unchanged in meaning (the virtual robot turns with the real one).
Twist2 polar_law(const PolarCoordinates& pc, const PolarGains& g, bool reverse);

class PolarController final : public Controller {
 public:
  PolarController(const PolarGains& gains, bool reverse) : gains_(gains), reverse_(reverse) {}
  Command step(const Observation& obs) override;

 private:
  PolarGains gains_;
  bool reverse_;
};

ControllerEntry polar_entry();

}  // namespace trackbench
