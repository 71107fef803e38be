#include "render/polyline.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace trackbench::render {

std::vector<std::size_t> simplify_polyline(const std::vector<Eigen::Vector2d>& points,
                                           const PolylineTolerance& tolerance_m, double max_segment_m) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr double kCoincident = 1e-12;  // [m]
  std::vector<std::size_t> kept;
  if (points.empty()) return kept;
  kept.push_back(0);
  std::size_t anchor = 0;
  while (anchor + 1 < points.size()) {
    // Grow a chord from the anchor until a point can no longer end it; the last one that could
    // becomes the next anchor. The point right after the anchor always can, so this advances.
    const Eigen::Vector2d a = points[anchor];
    Eigen::Vector2d ref(1.0, 0.0);  // angles are measured from the first point that narrows the cone
    bool have_ref = false;
    double lo = -kInf, hi = kInf;  // [rad] chord directions within tolerance of every point so far
    double reach = 0.0;            // [m] farthest of them from the anchor
    std::size_t last_fit = anchor + 1;
    for (std::size_t j = anchor + 1; j < points.size(); ++j) {
      const Eigen::Vector2d v = points[j] - a;
      const double d = v.norm();
      const double angle = have_ref ? std::atan2(ref.x() * v.y() - ref.y() * v.x(), ref.dot(v)) : 0.0;
      // A point at the anchor only ends a chord of nothing, while nothing lies farther out.
      const bool fits =
          d > kCoincident ? angle >= lo && angle <= hi && d >= reach && d <= max_segment_m : reach <= kCoincident;
      if (!fits && j > anchor + 1) break;
      last_fit = j;
      if (!(d > kCoincident)) continue;
      reach = std::max(reach, d);
      const Eigen::Vector2d u = v / d;
      double t = tolerance_m(points[j], Eigen::Vector2d(-u.y(), u.x()));
      if (!(t >= 0.0)) t = 0.0;  // NaN or negative: keep the line exact
      if (!(t < d)) continue;    // within tolerance of the anchor itself: no constraint
      // The chord passes within t of this point when its direction is within asin(t / d) of it.
      const double half = std::asin(t / d);
      const double at = have_ref ? angle : 0.0;
      if (!have_ref) {
        ref = u;
        have_ref = true;
      }
      lo = std::max(lo, at - half);
      hi = std::min(hi, at + half);
    }
    kept.push_back(last_fit);
    anchor = last_fit;
  }
  return kept;
}

}  // namespace trackbench::render
