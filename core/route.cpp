#include "core/route.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/kinematics.h"

namespace trackbench {

namespace {

// Pieces shorter than this are left out: they would only carry rounding.
constexpr double kMinPieceLength_m = 1e-12;

Pose2 point_on(const PathPiece& p, double u_m) {
  const double k = p.curvature_1pm;
  Pose2 out;
  out.theta = p.heading_rad + k * u_m;
  if (std::abs(k) * u_m < 1e-9) {  // a line, or so little of an arc that the chord is exact
    out.x = p.x_m + u_m * std::cos(p.heading_rad + 0.5 * k * u_m);
    out.y = p.y_m + u_m * std::sin(p.heading_rad + 0.5 * k * u_m);
  } else {
    out.x = p.x_m + (std::sin(out.theta) - std::sin(p.heading_rad)) / k;
    out.y = p.y_m - (std::cos(out.theta) - std::cos(p.heading_rad)) / k;
  }
  return out;
}

// Appends a piece starting where the last one ends (the first at `start`).
void append(std::vector<PathPiece>& pieces, const Pose2& start, double length_m, double curvature_1pm) {
  if (length_m < kMinPieceLength_m) return;
  PathPiece p;
  const Pose2 at = pieces.empty() ? start : point_on(pieces.back(), pieces.back().length_m);
  p.x_m = at.x;
  p.y_m = at.y;
  p.heading_rad = at.theta;
  p.length_m = length_m;
  p.curvature_1pm = curvature_1pm;
  pieces.push_back(p);
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// One phase of the speed profile: constant acceleration from (t0, s0, v0) for duration_s.
struct Phase {
  double t0_s = 0.0, s0_m = 0.0, v0_mps = 0.0, accel_mps2 = 0.0, length_m = 0.0, duration_s = 0.0;
};

class Route final : public Trajectory {
 public:
  explicit Route(const RouteParams& p) : limits_(p.limits) {
    if (p.pieces.empty()) throw std::invalid_argument("route: the path has no length");
    if (!(limits_.cruise_mps > 0.0 && limits_.accel_mps2 > 0.0 && limits_.decel_mps2 > 0.0 &&
          limits_.lateral_accel_mps2 >= 0.0))
      throw std::invalid_argument("route: the speed and acceleration limits must be > 0");
    if (p.laps < 1) throw std::invalid_argument("route: laps must be >= 1");
    for (int lap = 0; lap < p.laps; ++lap)
      for (const PathPiece& piece : p.pieces) {
        pieces_.push_back(piece);
        piece_start_m_.push_back(length_m_);
        length_m_ += piece.length_m;
      }
    lap_length_m_ = length_m_ / p.laps;
    size_m_ = p.size_m > 0.0 ? p.size_m : half_larger_side();
    build_profile();
  }

  ReferenceSample sample(double t_s) const override {
    const auto [s, v] = progress_at(t_s);
    const size_t k = piece_at(s);
    const Pose2 at = point_on(pieces_[k], std::clamp(s - piece_start_m_[k], 0.0, pieces_[k].length_m));
    ReferenceSample out;
    out.t = t_s;
    out.pose = {at.x, at.y, wrap_angle(at.theta)};
    out.twist.v = v;
    out.twist.omega = v * pieces_[k].curvature_1pm;
    return out;
  }

  double size_m() const override { return size_m_; }
  double end_time_s() const override { return end_time_s_; }
  double path_time_scale_s() const override { return end_time_s_; }

  // The closest point of the path within half a lap (of arc length) of where the reference is at
  // the hint, so on a closed route driven several times the projection stays on its lap. Each
  // piece is projected on exactly (a line's foot, an arc's angle about its centre).
  double closest_time(double x_m, double y_m, double hint_s) const override {
    const double s_hint = s_at_time(hint_s);
    const double lo = s_hint - 0.5 * lap_length_m_ - 1e-9, hi = s_hint + 0.5 * lap_length_m_ + 1e-9;
    double best_s = std::clamp(s_hint, 0.0, length_m_), best_d2 = std::numeric_limits<double>::infinity();
    const auto consider = [&](size_t k, double u) {
      const Pose2 c = point_on(pieces_[k], u);
      const double d2 = (c.x - x_m) * (c.x - x_m) + (c.y - y_m) * (c.y - y_m);
      const double s = piece_start_m_[k] + u;
      if (d2 < best_d2 - 1e-18 || (d2 <= best_d2 + 1e-18 && std::abs(s - s_hint) < std::abs(best_s - s_hint))) {
        best_d2 = d2;
        best_s = s;
      }
    };
    for (size_t k = 0; k < pieces_.size(); ++k) {
      const PathPiece& p = pieces_[k];
      const double u_lo = std::max(0.0, lo - piece_start_m_[k]), u_hi = std::min(p.length_m, hi - piece_start_m_[k]);
      if (u_lo > u_hi) continue;
      consider(k, u_lo);
      consider(k, u_hi);
      consider(k, std::clamp(unclamped_projection(p, x_m, y_m), u_lo, u_hi));
    }
    return time_at_arc_length(best_s);
  }

  double arc_length(double t0_s, double t1_s) const override { return s_at_time(t1_s) - s_at_time(t0_s); }

 private:
  // Where along the piece (x, y) projects: for an arc, the angle about its centre measured in the
  // direction of travel from the start, in [0, 2 pi), or the nearer end when it is past the end.
  static double unclamped_projection(const PathPiece& p, double x_m, double y_m) {
    const double c = std::cos(p.heading_rad), s = std::sin(p.heading_rad);
    if (p.curvature_1pm == 0.0) return (x_m - p.x_m) * c + (y_m - p.y_m) * s;
    const double r = 1.0 / p.curvature_1pm;  // signed: the centre is r along the left normal
    const double cx = p.x_m - r * s, cy = p.y_m + r * c;
    const double a0 = std::atan2(p.y_m - cy, p.x_m - cx), a = std::atan2(y_m - cy, x_m - cx);
    double turned = (a - a0) * (p.curvature_1pm > 0.0 ? 1.0 : -1.0);
    turned = std::fmod(std::fmod(turned, 2.0 * M_PI) + 2.0 * M_PI, 2.0 * M_PI);
    const double u = turned * std::abs(r);
    if (u <= p.length_m) return u;
    // Past the arc's end: the nearer end by angle.
    return (2.0 * M_PI * std::abs(r) - u) < (u - p.length_m) ? 0.0 : p.length_m;
  }

  size_t piece_at(double s_m) const {
    const auto it = std::upper_bound(piece_start_m_.begin(), piece_start_m_.end(), s_m);
    return it == piece_start_m_.begin() ? 0 : static_cast<size_t>(it - piece_start_m_.begin()) - 1;
  }

  const Phase& phase_at_time(double t_s) const {
    size_t lo = 0, hi = phases_.size();
    while (hi - lo > 1) {
      const size_t mid = (lo + hi) / 2;
      (phases_[mid].t0_s <= t_s ? lo : hi) = mid;
    }
    return phases_[lo];
  }

  // Arc length [m] and speed [m/s] of the reference at t: at rest at the start before 0 and at the
  // end after end_time_s_.
  std::pair<double, double> progress_at(double t_s) const {
    if (t_s <= 0.0) return {0.0, 0.0};
    if (t_s >= end_time_s_) return {length_m_, 0.0};
    const Phase& ph = phase_at_time(t_s);
    const double tau = t_s - ph.t0_s;
    return {std::clamp(ph.s0_m + ph.v0_mps * tau + 0.5 * ph.accel_mps2 * tau * tau, ph.s0_m, ph.s0_m + ph.length_m),
            std::max(0.0, ph.v0_mps + ph.accel_mps2 * tau)};
  }
  double s_at_time(double t_s) const { return progress_at(t_s).first; }

  double time_at_arc_length(double s_m) const {
    if (s_m <= 0.0) return 0.0;
    if (s_m >= length_m_) return end_time_s_;
    size_t lo = 0, hi = phases_.size();
    while (hi - lo > 1) {
      const size_t mid = (lo + hi) / 2;
      (phases_[mid].s0_m <= s_m ? lo : hi) = mid;
    }
    const Phase& ph = phases_[lo];
    const double x = std::clamp(s_m - ph.s0_m, 0.0, ph.length_m);
    // s0 + v0 tau + a tau^2 / 2 = s0 + x, in the form that is stable for a -> 0 and v0 = 0.
    const double root = std::sqrt(std::max(0.0, ph.v0_mps * ph.v0_mps + 2.0 * ph.accel_mps2 * x));
    const double sum = ph.v0_mps + root;
    return ph.t0_s + (sum > 0.0 ? 2.0 * x / sum : 0.0);
  }

  // The highest speed each piece allows: the cruise, and on an arc the lateral limit.
  double piece_limit(const PathPiece& p) const {
    double v = limits_.cruise_mps;
    if (limits_.lateral_accel_mps2 > 0.0 && p.curvature_1pm != 0.0)
      v = std::min(v, std::sqrt(limits_.lateral_accel_mps2 / std::abs(p.curvature_1pm)));
    return v;
  }

  // The classic two passes over the pieces' boundaries: the speed at each boundary is the least
  // of the pieces' limits on both sides, what the acceleration allows from the start, and what the
  // deceleration allows to the stop at the end. Within a piece the speed then rises at the
  // acceleration limit, holds at the piece's limit and falls at the deceleration limit.
  void build_profile() {
    const size_t n = pieces_.size();
    const double a = limits_.accel_mps2, d = limits_.decel_mps2;
    std::vector<double> v(n + 1, 0.0);
    for (size_t k = 1; k < n; ++k) v[k] = std::min(piece_limit(pieces_[k - 1]), piece_limit(pieces_[k]));
    for (size_t k = 0; k < n; ++k) v[k + 1] = std::min(v[k + 1], std::sqrt(v[k] * v[k] + 2.0 * a * pieces_[k].length_m));
    for (size_t k = n; k-- > 0;) v[k] = std::min(v[k], std::sqrt(v[k + 1] * v[k + 1] + 2.0 * d * pieces_[k].length_m));

    double t = 0.0;
    const auto add_phase = [&](double s0, double v0, double accel, double length) {
      if (length <= 0.0) return;
      const double v1 = std::sqrt(std::max(0.0, v0 * v0 + 2.0 * accel * length));
      const double duration = v0 + v1 > 0.0 ? 2.0 * length / (v0 + v1) : 0.0;
      phases_.push_back({t, s0, v0, accel, length, duration});
      t += duration;
    };
    for (size_t k = 0; k < n; ++k) {
      const double L = pieces_[k].length_m, s0 = piece_start_m_[k], top = piece_limit(pieces_[k]);
      const double va = v[k], vb = v[k + 1];
      // Where the rise from va meets the fall to vb: va^2 + 2 a x = vb^2 + 2 d (L - x).
      const double x_meet = std::clamp((vb * vb - va * va + 2.0 * d * L) / (2.0 * (a + d)), 0.0, L);
      const double peak = std::sqrt(va * va + 2.0 * a * x_meet);
      if (peak <= top) {
        add_phase(s0, va, a, x_meet);
        add_phase(s0 + x_meet, peak, -d, L - x_meet);
      } else {
        const double x_rise = std::clamp((top * top - va * va) / (2.0 * a), 0.0, L);
        const double x_fall = std::clamp((top * top - vb * vb) / (2.0 * d), 0.0, L - x_rise);
        add_phase(s0, va, a, x_rise);
        add_phase(s0 + x_rise, top, 0.0, L - x_rise - x_fall);
        add_phase(s0 + L - x_fall, top, -d, x_fall);
      }
    }
    end_time_s_ = t;
  }

  double half_larger_side() const {
    double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
    for (const PathPiece& p : pieces_)
      for (int i = 0; i <= 32; ++i) {
        const Pose2 c = point_on(p, p.length_m * i / 32.0);
        x0 = std::min(x0, c.x), x1 = std::max(x1, c.x), y0 = std::min(y0, c.y), y1 = std::max(y1, c.y);
      }
    return std::max(0.5 * std::max(x1 - x0, y1 - y0), 1e-3);
  }

  SpeedProfileLimits limits_;
  std::vector<PathPiece> pieces_;
  std::vector<double> piece_start_m_;
  double length_m_ = 0.0, lap_length_m_ = 0.0, size_m_ = 1.0, end_time_s_ = 0.0;
  std::vector<Phase> phases_;
};

std::unique_ptr<Trajectory> make_route_from(const ParamSet& p);

}  // namespace

std::vector<PathPiece> pieces_from_segments(const Pose2& start, const std::vector<std::pair<double, double>>& segments) {
  std::vector<PathPiece> pieces;
  for (size_t i = 0; i < segments.size(); ++i) {
    const auto [length, turn] = segments[i];
    if (!(length > 0.0))
      throw std::invalid_argument("segment " + std::to_string(i) + ": length must be > 0, got " + num(length));
    const size_t before = pieces.size();
    append(pieces, start, length, turn / length);
    if (pieces.size() == before) continue;
    // The path may not leave the world (docs/outputs.md, Limits): a line stays within the square
    // when its ends do, and an arc is sampled finely enough that it cannot bulge out unseen by more
    // than a part in a thousand of its radius.
    const PathPiece& piece = pieces.back();
    for (int k = 64; k >= 1; --k) {  // the end first: where a line that leaves the world gets to
      const Pose2 at = point_on(piece, piece.length_m * k / 64.0);
      if (!(std::abs(at.x) <= kMaxWorldCoordinate_m && std::abs(at.y) <= kMaxWorldCoordinate_m))
        throw std::invalid_argument("segment " + std::to_string(i) + " reaches (" + num(at.x) + ", " + num(at.y) +
                                    "), beyond " + num(kMaxWorldCoordinate_m) + " m of the origin (kMaxWorldCoordinate_m)");
    }
  }
  return pieces;
}

std::vector<PathPiece> pieces_from_corners(const CornerPath& path) {
  const auto& P = path.points_m;
  const size_t n = P.size();
  if (n < (path.closed ? 3u : 2u))
    throw std::invalid_argument("expected at least " + std::string(path.closed ? "3 waypoints for a closed" : "2 waypoints for an open") +
                                " path, got " + std::to_string(n));
  if (path.radius_m.size() != n) throw std::invalid_argument("one corner radius per waypoint expected");
  const size_t edges = path.closed ? n : n - 1;
  std::vector<double> dir(edges), len(edges);
  for (size_t i = 0; i < edges; ++i) {
    const auto& a = P[i];
    const auto& b = P[(i + 1) % n];
    len[i] = std::hypot(b.first - a.first, b.second - a.second);
    if (!(len[i] > 1e-9))
      throw std::invalid_argument("waypoint " + std::to_string((i + 1) % n) + " repeats waypoint " + std::to_string(i) +
                                  (path.closed && i + 1 == n ? " (the path closes from the last to the first)" : ""));
    dir[i] = std::atan2(b.second - a.second, b.first - a.first);
  }
  // At each corner: the turn and how far the arc reaches along the edges on both sides.
  std::vector<double> turn(n, 0.0), reach(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    if (!path.closed && (i == 0 || i == n - 1)) continue;
    const double in = dir[(i + edges - 1) % edges], out = dir[i % edges];
    turn[i] = wrap_angle(out - in);
    if (std::abs(turn[i]) < 1e-12) {
      turn[i] = 0.0;
      continue;
    }
    if (std::abs(turn[i]) > M_PI - 1e-9)
      throw std::invalid_argument("waypoint " + std::to_string(i) + ": the path turns back on itself");
    const double r = path.radius_m[i];
    if (!(r > 0.0))
      throw std::invalid_argument("waypoint " + std::to_string(i) + ": the corner turns by " + num(turn[i]) +
                                  " rad and needs a radius > 0 (a wheeled robot cannot turn on a point at speed)");
    reach[i] = r * std::tan(0.5 * std::abs(turn[i]));
  }
  std::vector<double> straight(edges);
  for (size_t i = 0; i < edges; ++i) {
    const size_t j = (i + 1) % n;
    straight[i] = len[i] - reach[i] - reach[j];
    if (straight[i] < -1e-12)
      throw std::invalid_argument("waypoints " + std::to_string(i) + " and " + std::to_string(j) + ": their corner arcs need " +
                                  num(reach[i] + reach[j]) + " m of the " + num(len[i]) +
                                  " m edge between them; make the radii smaller");
  }
  const Pose2 start{P[0].first + reach[0] * std::cos(dir[0]), P[0].second + reach[0] * std::sin(dir[0]), dir[0]};
  std::vector<PathPiece> pieces;
  for (size_t i = 0; i < edges; ++i) {
    append(pieces, start, std::max(0.0, straight[i]), 0.0);
    const size_t j = (i + 1) % n;
    if (turn[j] != 0.0 && (path.closed || j != n - 1))
      append(pieces, start, path.radius_m[j] * std::abs(turn[j]), (turn[j] > 0.0 ? 1.0 : -1.0) / path.radius_m[j]);
  }
  return pieces;
}

std::unique_ptr<Trajectory> make_route(const RouteParams& p) { return std::make_unique<Route>(p); }

namespace {
std::unique_ptr<Trajectory> make_route_from(const ParamSet& p) {
  RouteParams r;
  if (p.has("segments")) {
    std::vector<std::pair<double, double>> segments;
    for (const auto& row : p.number_matrix("segments")) segments.emplace_back(row[0], row[1]);
    const NumberList& start = p.number_list("start");
    r.pieces = pieces_from_segments(Pose2{start[0], start[1], start[2]}, segments);
  } else {
    CornerPath corners;
    corners.closed = p.boolean("closed");
    for (const auto& row : p.number_matrix("points")) {
      corners.points_m.emplace_back(row[0], row[1]);
      corners.radius_m.push_back(row.size() == 3 ? row[2] : p.number("corner_radius_m"));
    }
    r.pieces = pieces_from_corners(corners);
  }
  r.limits.cruise_mps = p.number("cruise_speed_mps");
  r.limits.accel_mps2 = p.number("accel_mps2");
  r.limits.decel_mps2 = p.number("decel_mps2");
  r.limits.lateral_accel_mps2 = p.number("lateral_accel_mps2");
  r.laps = static_cast<int>(p.integer("laps"));
  r.size_m = p.number("size_m");
  return make_route(r);
}
}  // namespace

TrajectoryEntry route_entry() {
  TrajectoryEntry e;
  e.name = "route";
  e.summary =
      "open or closed route of lines and arcs (waypoints with rounded corners, a CSV file, or segments), "
      "driven from rest to rest with speed and acceleration limits; the reference stops at its end";
  e.params = {
      ParamSpec::number_matrix("points", std::nullopt, "m",
                               "waypoints [x, y] or [x, y, corner radius], joined by straight lines whose corners "
                               "are rounded by tangent arcs")
          .world_coordinate()
          .optional_key(),
      ParamSpec::string("file", std::nullopt,
                        "CSV of waypoints instead of `points`: a header naming x_m, y_m and optionally radius_m, "
                        "then one waypoint a line; relative to the scenario's folder")
          .optional_key(),
      ParamSpec::number_matrix("segments", std::nullopt, "",
                               "instead of waypoints: pieces [length m, turn rad] from `start`, a line when the "
                               "turn is 0 and else an arc of radius length / |turn| (> 0 turns left)")
          .optional_key(),
      ParamSpec::number_list("start", NumberList{0.0, 0.0, 0.0}, "", "start pose [x m, y m, heading rad] of `segments`")
          .with_length(3)
          .world_coordinate(),
      ParamSpec::number("corner_radius_m", 0.2, "m", "radius of the corners whose waypoint gives none").at_least(0),
      ParamSpec::boolean("closed", false, "the waypoints close from the last to the first (a loop)"),
      ParamSpec::integer("laps", 1, "times a closed route is driven before the stop").at_least(1).at_most(10000),
      ParamSpec::number("cruise_speed_mps", 0.3, "m/s", "the speed on straight pieces").greater_than(0).at_most(100),
      ParamSpec::number("accel_mps2", 0.5, "m/s^2", "the most the reference speed rises per second")
          .greater_than(0)
          .at_most(1000),
      ParamSpec::number("decel_mps2", 0.5, "m/s^2", "the most the reference speed falls per second")
          .greater_than(0)
          .at_most(1000),
      ParamSpec::number("lateral_accel_mps2", 0.0, "m/s^2",
                        "on arcs the speed is at most sqrt(this * radius); 0: no lateral limit")
          .at_least(0)
          .at_most(1000),
      ParamSpec::number("size_m", 0.0, "m", "base of the *_pct metrics; 0 takes half the larger side of the path's bounding box")
          .at_least(0),
  };
  e.check = [](const ParamSet& p) -> std::string {
    // The scenario loader reads `file` into `points` (and drops the key), so points and file are one source.
    const bool has_points = p.has("points"), has_segments = p.has("segments");
    if (p.has("file")) return "file: the waypoint file was not read";
    if (!has_points && !has_segments) return "points: give the route as points, file or segments";
    if (has_segments && has_points) return "segments: give the route as points, file or segments, not two of them";
    if (has_points) {
      for (const auto& row : p.number_matrix("points")) {
        if (row.size() != 2 && row.size() != 3)
          return "points: expected rows [x, y] or [x, y, radius], got a row of " + std::to_string(row.size());
        if (row.size() == 3 && row[2] < 0.0) return "points: a corner radius must be >= 0, got " + num(row[2]);
      }
    }
    if (has_segments) {
      for (const auto& row : p.number_matrix("segments"))
        if (row.size() != 2) return "segments: expected rows [length, turn], got a row of " + std::to_string(row.size());
      if (p.boolean("closed")) return "closed: a route of segments is open (drive it again with another scenario)";
    }
    if (p.integer("laps") > 1 && !p.boolean("closed")) return "laps: only a closed route is driven more than once";
    try {
      make_route_from(p);
    } catch (const std::invalid_argument& bad) {
      return std::string(has_segments ? "segments: " : "points: ") + bad.what();
    }
    return "";
  };
  e.create = [](const ParamSet& p) { return make_route_from(p); };
  return e;
}

}  // namespace trackbench
