#include "controllers/pure_pursuit.h"

#include <cmath>

#include "controllers/frame_error.h"

namespace trackbench {

double pure_pursuit_curvature(const Pose2& robot, const Pose2& goal) {
  const RobotFrameError g = robot_frame_error(robot, goal);
  const double L2 = g.ex * g.ex + g.ey * g.ey;
  // Below a micrometre the goal point gives no direction; go straight.
  if (L2 < 1e-12) return 0.0;
  return 2.0 * g.ey / L2;
}

Command PurePursuitController::step(const Observation& obs) {
  const RobotFrameError e = robot_frame_error(obs.pose, obs.reference.pose);
  const double v = obs.reference.twist.v * std::cos(e.etheta) + p_.k_v * e.ex;
  return Command::from_twist({v, pure_pursuit_curvature(obs.pose, obs.preview.pose) * v});
}

ControllerEntry pure_pursuit_entry() {
  ControllerEntry e;
  e.name = "pure_pursuit";
  e.summary = "pure pursuit (Coulter 1992) on a time look-ahead point, with an along-track speed law";
  e.params = {
      ParamSpec::number("lookahead_s", 2.0, "s",
                        "how far ahead in time the goal point is taken; look-ahead distance ~ v_r "
                        "lookahead_s. Short: oscillates; long: cuts corners")
          .greater_than(0),
      ParamSpec::number("k_v", 1.0, "1/s",
                        "speed correction per metre of along-track error; keeps the robot level with "
                        "the timed reference")
          .at_least(0),
  };
  e.create = [](const ParamSet& p, const ControllerSetup&) -> std::unique_ptr<Controller> {
    return std::make_unique<PurePursuitController>(PurePursuitParams{p.number("lookahead_s"), p.number("k_v")});
  };
  return e;
}

}  // namespace trackbench
