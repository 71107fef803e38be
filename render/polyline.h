// Thinning a poly-line before it is drawn: a driven path logged at 100 Hz has a point every
// millimetre or so, far closer than a frame can show, and llvmpipe pays per triangle. Pure
// geometry (no GL), tested alone.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <limits>
#include <vector>

namespace trackbench::render {

// [m] how far the drawn line may pass from a point at `point`, measured along `unit_normal`
// (the normal of the chord that replaces it): a fraction of a pixel there.
using PolylineTolerance = std::function<double(const Eigen::Vector2d& point, const Eigen::Vector2d& unit_normal)>;

// Indices of the points to keep, ascending, the first and the last always among them: every
// point left out lies within tolerance_m of the kept segment that replaces it, and a kept
// segment is longer than max_segment_m only where two consecutive input points already are.
// One pass, O(n): from each kept point the chord may turn only inside the cone of directions
// that passes within tolerance of every point since (each point narrows it), and it must end
// at least as far out as any of them, so a path that doubles back keeps its turning point.
std::vector<std::size_t> simplify_polyline(const std::vector<Eigen::Vector2d>& points,
                                           const PolylineTolerance& tolerance_m,
                                           double max_segment_m = std::numeric_limits<double>::infinity());

}  // namespace trackbench::render
