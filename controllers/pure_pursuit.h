// pure_pursuit: R. C. Coulter, "Implementation of the Pure Pursuit Path Tracking Algorithm",
// Carnegie Mellon University, CMU-RI-TR-92-01, 1992. The robot steers on the arc through a goal
// point ahead on the path: curvature kappa = 2 g_y / L^2, with (g_x, g_y) the goal point in the
// robot frame and L its distance.
//
// The Observation carries the reference at t and at t + preview_horizon_s() only, so the goal
// point is chosen by time, not by distance: it is the reference lookahead_s ahead, at a distance
// that grows with the reference speed (about v_r lookahead_s when on track). Pure pursuit steers
// only; the timed reference also needs a speed law, here
//     v = v_r cos(e_theta) + k_v e_x,   omega = kappa v,
// with e_x, e_theta the robot-frame error to the reference at t (frame_error.h).
#pragma once

#include "controllers/controller.h"

namespace trackbench {

struct PurePursuitParams {
  double lookahead_s = 2.0;  // [s]
  double k_v = 1.0;          // [1/s] along-track gain
};

// Eq. of Coulter 1992 section 2: kappa = 2 g_y / L^2 [1/m]; 0 when the goal point is at the robot.
double pure_pursuit_curvature(const Pose2& robot, const Pose2& goal);

class PurePursuitController final : public Controller {
 public:
  explicit PurePursuitController(const PurePursuitParams& p) : p_(p) {}
  Command step(const Observation& obs) override;
  double preview_horizon_s() const override { return p_.lookahead_s; }

 private:
  PurePursuitParams p_;
};

ControllerEntry pure_pursuit_entry();

}  // namespace trackbench
