// Seeded sensor noise. One generator per run, seeded from the scenario's seed, so the same
// scenario and seed give the same noise on every machine: the normal deviates are made here
// (Box-Muller on the engine's raw 64-bit output) rather than by std::normal_distribution, whose
// algorithm differs between standard libraries.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "core/types.h"

namespace trackbench {

struct SensorNoise {
  double pose_xy_std_m = 0.0;        // on x and y of the measured pose
  double pose_theta_std_rad = 0.0;   // on the measured heading
  double wheel_speed_std_radps = 0.0;  // on each measured wheel speed
  bool any() const { return pose_xy_std_m > 0 || pose_theta_std_rad > 0 || wheel_speed_std_radps > 0; }
};

class NoiseSource {
 public:
  explicit NoiseSource(std::uint64_t seed) : engine_(seed) {}

  // A standard normal deviate.
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    // Two uniforms in (0, 1] from the top 53 bits of the engine's output.
    const double u1 = (static_cast<double>(engine_() >> 11) + 1.0) * 0x1.0p-53;
    const double u2 = (static_cast<double>(engine_() >> 11) + 1.0) * 0x1.0p-53;
    const double radius = std::sqrt(-2.0 * std::log(u1));
    spare_ = radius * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return radius * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace trackbench
