// Waypoints of a route from a CSV file (reference.file): a header naming the columns x_m, y_m and
// optionally radius_m (a corner's radius), then one waypoint per line. Blank lines and lines
// starting with '#' are skipped.
#pragma once

#include <string>

#include "core/params.h"

namespace trackbench {

// Rows [x, y] or, with a radius_m column, [x, y, radius]. Throws ConfigError with a one-line
// "FILE:LINE: column: message": a missing or unknown column, a row of the wrong length, a value
// that is not a finite number (a subnormal such as 4e-320 is one) or lies beyond
// kMaxWorldCoordinate_m (10 km), a negative radius, a waypoint that repeats the one before it, or
// fewer than two waypoints.
NumberMatrix read_waypoint_csv(const std::string& path);

}  // namespace trackbench
