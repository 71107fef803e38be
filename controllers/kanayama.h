// kanayama: the tracking law of Y. Kanayama, Y. Kimura, F. Miyazaki, T. Noguchi, "A stable
// tracking control method for an autonomous mobile robot", IEEE ICRA 1990, pp. 384-389:
//     v     = v_r cos(e_theta) + K_x e_x
//     omega = omega_r + v_r (K_y e_y + K_theta sin(e_theta))
// with the robot-frame error of controllers/frame_error.h. Lyapunov-stable for K_x, K_y,
// K_theta > 0 and v_r > 0; linearised about e = 0 the lateral error obeys
// e_y'' + v_r K_theta e_y' + v_r^2 K_y e_y = 0, critically damped for K_theta = 2 sqrt(K_y).
#pragma once

#include "controllers/controller.h"

namespace trackbench {

struct KanayamaGains {
  // Kanayama et al. used K_x = 10 1/s, K_y = 6.4e-3 1/cm^2 = 64 1/m^2, K_theta = 0.16 1/cm =
  // 16 1/m (critically damped). K_y and K_theta are kept. K_x = 10 1/s is too fast for the
  // paper's motor with no inner loop: the along-track loop K_x / s times the motor's resonance
  // (peak 1 / (2 zeta) = 10 at 87.7 rad/s, zeta = 0.049) has |L| = 10 / 87.7 * 10 = 1.2 > 1 where
  // its phase reaches -180 deg. K_x = 1 1/s keeps that peak at 0.12.
  double k_x = 1.0;       // [1/s]
  double k_y = 64.0;      // [1/m^2]
  double k_theta = 16.0;  // [1/m]
};

Twist2 kanayama_law(const Pose2& robot, const ReferenceSample& reference, const KanayamaGains& g);

class KanayamaController final : public Controller {
 public:
  explicit KanayamaController(const KanayamaGains& g) : g_(g) {}
  Command step(const Observation& obs) override {
    return Command::from_twist(kanayama_law(obs.pose, obs.reference, g_));
  }

 private:
  KanayamaGains g_;
};

ControllerEntry kanayama_entry();

}  // namespace trackbench
