// Routes: a path of straight lines and circular arcs, parameterised by arc length and driven
// from rest to rest along a speed profile with acceleration, deceleration and lateral-
// acceleration limits. Unlike the periodic trajectories (circle, figure eight, waypoints) a
// route has an end: the reference stops there and stays, and the metrics can say whether the
// robot got there (docs/metrics.md).
#pragma once

#include <memory>
#include <vector>

#include "core/trajectory.h"

namespace trackbench {

// One piece of the path: a straight line (curvature 0) or an arc of constant curvature
// (> 0 turns left, counter-clockwise), starting at (x, y) heading `heading_rad`.
struct PathPiece {
  double x_m = 0.0, y_m = 0.0, heading_rad = 0.0;
  double length_m = 0.0;
  double curvature_1pm = 0.0;  // [1/m]
};

// A path given as pieces of length, turn: a piece [L, 0] is a line of length L, [L, phi] an arc of
// length L turning by phi (radius L / |phi|), one after the other from the start pose.
std::vector<PathPiece> pieces_from_segments(const Pose2& start, const std::vector<std::pair<double, double>>& segments);

// Straight lines through the waypoints, each interior corner rounded by the tangent arc of its
// radius (radius_m[i] for waypoint i; ignored where the path goes straight on). A closed path also
// rounds the corners at the first and the last waypoint and starts where the first corner's arc
// ends, on the edge from waypoint 0 to waypoint 1 (at waypoint 0 itself when it is no corner).
// Throws std::invalid_argument naming the waypoint: fewer than 2 (3 closed) waypoints, two
// consecutive ones closer than 1e-9 m, a corner of zero radius that turns, a turn back on itself,
// or arcs too large for the edges between them.
struct CornerPath {
  std::vector<std::pair<double, double>> points_m;
  std::vector<double> radius_m;  // one per point
  bool closed = false;
};
std::vector<PathPiece> pieces_from_corners(const CornerPath& path);

struct SpeedProfileLimits {
  double cruise_mps = 0.3;       // the speed on straight pieces
  double accel_mps2 = 0.5;       // the most the speed rises per second
  double decel_mps2 = 0.5;       // the most it falls per second
  double lateral_accel_mps2 = 0.0;  // v^2 |curvature| on arcs at most this; 0: no limit
};

struct RouteParams {
  std::vector<PathPiece> pieces;  // laid end to end, each starting where the one before ends
  SpeedProfileLimits limits;
  int laps = 1;         // a closed path driven this many times (the pieces repeat) before the stop
  double size_m = 0.0;  // base of the *_pct metrics; 0: half the larger side of the bounding box
};

// The route as a trajectory: time-optimal under the limits (the speed is the least of the cruise,
// the lateral limit of the piece, the rise from the start and the fall to the end), exact in
// closed form (each phase has constant acceleration), so the reference speed is what the profile
// says to rounding. After end_time_s() the reference stands at the end of the path.
// Throws std::invalid_argument for an empty path, or limits that are not > 0 (lateral >= 0).
std::unique_ptr<Trajectory> make_route(const RouteParams& p);

// The registry entry (`reference.type: route`); the trajectory registry lists it.
TrajectoryEntry route_entry();

}  // namespace trackbench
