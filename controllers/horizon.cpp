#include "controllers/horizon.h"

#include <cmath>

#include "core/kinematics.h"

namespace trackbench {

ReferenceSample advance_held_twist(const ReferenceSample& from, double dt_s) {
  ReferenceSample r = from;
  r.t = from.t + dt_s;
  const double v = from.twist.v, w = from.twist.omega, th = from.pose.theta;
  const double dth = w * dt_s;
  // sin(dth)/w and (1 - cos(dth))/w, by their series where w dt is small.
  double s, c;
  if (std::abs(dth) < 1e-6) {
    s = dt_s * (1.0 - dth * dth / 6.0);
    c = dt_s * dth * 0.5;
  } else {
    s = std::sin(dth) / w;
    c = (1.0 - std::cos(dth)) / w;
  }
  r.pose.x = from.pose.x + v * (std::cos(th) * s - std::sin(th) * c);
  r.pose.y = from.pose.y + v * (std::sin(th) * s + std::cos(th) * c);
  r.pose.theta = wrap_angle(th + dth);
  return r;
}

std::vector<ReferenceSample> complete_horizon(const Observation& obs, int n, double period_s) {
  std::vector<ReferenceSample> out;
  out.reserve(n > 0 ? static_cast<std::size_t>(n) : 0);
  for (int i = 0; i < n; ++i) {
    if (static_cast<std::size_t>(i) < obs.horizon.size()) {
      out.push_back(obs.horizon[static_cast<std::size_t>(i)]);
    } else {
      const ReferenceSample& last = out.empty() ? obs.reference : out.back();
      out.push_back(advance_held_twist(last, period_s));
    }
  }
  return out;
}

}  // namespace trackbench
