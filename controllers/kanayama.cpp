#include "controllers/kanayama.h"

#include <cmath>

#include "controllers/frame_error.h"

namespace trackbench {

Twist2 kanayama_law(const Pose2& robot, const ReferenceSample& reference, const KanayamaGains& g) {
  const RobotFrameError e = robot_frame_error(robot, reference.pose);
  const double v_r = reference.twist.v;
  return {v_r * std::cos(e.etheta) + g.k_x * e.ex,
          reference.twist.omega + v_r * (g.k_y * e.ey + g.k_theta * std::sin(e.etheta))};
}

ControllerEntry kanayama_entry() {
  ControllerEntry e;
  e.name = "kanayama";
  e.summary = "Kanayama et al. 1990 tracking law (robot-frame error, v_r/omega_r feedforward)";
  e.params = {
      ParamSpec::number("k_x", 1.0, "1/s",
                        "along-track gain; Kanayama used 10, which excites the paper motor's resonance")
          .greater_than(0),
      ParamSpec::number("k_y", 64.0, "1/m^2", "lateral gain, scaled by v_r (Kanayama: 64)").greater_than(0),
      ParamSpec::number("k_theta", 16.0, "1/m",
                        "heading gain, scaled by v_r (Kanayama: 16 = 2 sqrt(k_y), critically damped)")
          .greater_than(0),
  };
  e.create = [](const ParamSet& p, const ControllerSetup&) -> std::unique_ptr<Controller> {
    return std::make_unique<KanayamaController>(
        KanayamaGains{p.number("k_x"), p.number("k_y"), p.number("k_theta")});
  };
  return e;
}

}  // namespace trackbench
