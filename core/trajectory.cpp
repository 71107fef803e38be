#include "core/trajectory.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/kinematics.h"
#include "core/route.h"

namespace trackbench {

namespace {

class Circle final : public Trajectory {
 public:
  explicit Circle(const CircleParams& p) : p_(p) {}

  ReferenceSample sample(double t_s) const override {
    const double rate = p_.direction * 2.0 * M_PI / p_.period_s;  // [rad/s]
    const double phi = p_.start_phase_rad + rate * t_s;
    ReferenceSample s;
    s.t = t_s;
    s.pose.x = p_.center_x_m + p_.radius_m * std::cos(phi);
    s.pose.y = p_.center_y_m + p_.radius_m * std::sin(phi);
    s.pose.theta = wrap_angle(phi + p_.direction * M_PI / 2.0);
    s.twist.v = p_.radius_m * std::abs(rate);
    s.twist.omega = rate;
    return s;
  }
  double size_m() const override { return p_.radius_m; }

  // The closest point is on the ray from the centre through (x, y); of the times the reference
  // passes it, the one within half a lap of the hint. (At the centre itself every point is
  // closest: atan2(0, 0) = 0 picks one.)
  double closest_time(double x_m, double y_m, double hint_s) const override {
    const double rate = p_.direction * 2.0 * M_PI / p_.period_s;
    const double phi_hint = p_.start_phase_rad + rate * hint_s;
    const double phi = std::atan2(y_m - p_.center_y_m, x_m - p_.center_x_m);
    return hint_s + wrap_angle(phi - phi_hint) / rate;
  }
  double arc_length(double t0_s, double t1_s) const override {
    return p_.radius_m * 2.0 * M_PI / p_.period_s * (t1_s - t0_s);
  }
  double path_time_scale_s() const override { return p_.period_s; }

 private:
  CircleParams p_;
};

class Line final : public Trajectory {
 public:
  Line(const LineParams& p, double size_m) : p_(p), size_m_(size_m) {}

  ReferenceSample sample(double t_s) const override {
    ReferenceSample s;
    s.t = t_s;
    s.pose.x = p_.start_x_m + p_.speed_mps * t_s * std::cos(p_.heading_rad);
    s.pose.y = p_.start_y_m + p_.speed_mps * t_s * std::sin(p_.heading_rad);
    s.pose.theta = wrap_angle(p_.heading_rad);
    s.twist.v = p_.speed_mps;
    s.twist.omega = 0.0;
    return s;
  }
  double size_m() const override { return size_m_; }

  // The foot of the perpendicular on the (infinite) line; a reference standing still (speed 0)
  // is one point, passed at every time: the hint.
  double closest_time(double x_m, double y_m, double hint_s) const override {
    if (!(p_.speed_mps > 0.0)) return hint_s;
    const double along =
        (x_m - p_.start_x_m) * std::cos(p_.heading_rad) + (y_m - p_.start_y_m) * std::sin(p_.heading_rad);
    return along / p_.speed_mps;
  }
  double arc_length(double t0_s, double t1_s) const override { return p_.speed_mps * (t1_s - t0_s); }

 private:
  LineParams p_;
  double size_m_;
};

// Heading and yaw rate of a planar path from the time derivatives of its position.
void fill_motion(double vx, double vy, double ax, double ay, ReferenceSample& s) {
  const double speed2 = vx * vx + vy * vy;
  s.twist.v = std::sqrt(speed2);
  s.pose.theta = wrap_angle(std::atan2(vy, vx));
  // omega = d/dt atan2(vy, vx) = (vx ay - vy ax) / |v|^2 (the curvature times the speed).
  s.twist.omega = speed2 > 0.0 ? (vx * ay - vy * ax) / speed2 : 0.0;
}

class FigureEight final : public Trajectory {
 public:
  explicit FigureEight(const FigureEightParams& p) : p_(p) {}

  ReferenceSample sample(double t_s) const override {
    const double a = p_.half_width_m;
    const double w = p_.direction * 2.0 * M_PI / p_.period_s;  // dphi/dt [rad/s]
    const double phi = p_.start_phase_rad + w * t_s;
    // Lemniscate of Gerono in its own frame and its time derivatives.
    const double X = a * std::sin(phi), Y = 0.5 * a * std::sin(2.0 * phi);
    const double dX = a * std::cos(phi) * w, dY = a * std::cos(2.0 * phi) * w;
    const double ddX = -a * std::sin(phi) * w * w, ddY = -2.0 * a * std::sin(2.0 * phi) * w * w;
    const double c = std::cos(p_.rotation_rad), s = std::sin(p_.rotation_rad);
    ReferenceSample out;
    out.t = t_s;
    out.pose.x = p_.center_x_m + c * X - s * Y;
    out.pose.y = p_.center_y_m + s * X + c * Y;
    fill_motion(c * dX - s * dY, s * dX + c * dY, c * ddX - s * ddY, s * ddX + c * ddY, out);
    return out;
  }
  double size_m() const override { return p_.half_width_m; }
  double path_time_scale_s() const override { return p_.period_s; }

 private:
  FigureEightParams p_;
};

// A closed path through waypoints, driven at one constant speed (its length / period_s).
//
// Shape: the periodic cubic spline in the chord-length parameter u (C2: its second derivatives
// M_i solve the cyclic system h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} =
// 6 ((y_{i+1} - y_i) / h_i - (y_i - y_{i-1}) / h_{i-1})), except along runs of three or more
// collinear waypoints going straight on: there the tangent at each waypoint of the run is the
// run's direction, so each segment between two of them is a cubic Hermite with both tangents
// along its chord, which is the straight chord itself (the spline alone bulges off a straight
// edge by millimetres). Such a path is C1 with a curvature step where a run ends.
//
// Time: the path is re-parametrised by arc length (tabulated by Gauss-Legendre quadrature, and
// inverted by Newton's method), so the reference speed is constant to rounding, not the chord
// parameter's rate, which varies along curved segments by a few per cent.
class Waypoints final : public Trajectory {
 public:
  explicit Waypoints(const WaypointsParams& p) : period_s_(p.period_s) {
    const size_t n = p.points_m.size();
    if (n < 3) throw std::invalid_argument("waypoints: expected at least 3 points, got " + std::to_string(n));
    if (!(p.period_s > 0.0)) throw std::invalid_argument("waypoints: period_s must be > 0");
    std::vector<double> knots(n + 1, 0.0);
    for (size_t i = 0; i < n; ++i) {
      const auto& a = p.points_m[i];
      const auto& b = p.points_m[(i + 1) % n];
      const double h = std::hypot(b.first - a.first, b.second - a.second);
      if (!(h > 1e-9))
        throw std::invalid_argument("waypoints: points " + std::to_string(i) + " and " +
                                    std::to_string((i + 1) % n) + " coincide");
      knots[i + 1] = knots[i] + h;
      points_.emplace_back(a.first, a.second);
    }
    const auto chord = [&](size_t i) { return knots[i + 1] - knots[i]; };
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
    Eigen::MatrixXd rhs(static_cast<Eigen::Index>(n), 2);
    for (size_t i = 0; i < n; ++i) {
      const size_t prev = (i + n - 1) % n, next = (i + 1) % n;
      const double h_prev = chord(prev), h = chord(i);
      const auto r = static_cast<Eigen::Index>(i);
      A(r, static_cast<Eigen::Index>(prev)) += h_prev;
      A(r, r) += 2.0 * (h_prev + h);
      A(r, static_cast<Eigen::Index>(next)) += h;
      rhs.row(r) = 6.0 * ((points_[next] - points_[i]) / h - (points_[i] - points_[prev]) / h_prev).transpose();
    }
    // Strictly diagonally dominant, so LU without pivoting trouble; n is small.
    const Eigen::MatrixXd M = A.partialPivLu().solve(rhs);
    // The spline's tangent d/du at each waypoint, from the segment that starts there.
    for (size_t i = 0; i < n; ++i) {
      const size_t next = (i + 1) % n;
      const Eigen::Vector2d m0 = M.row(static_cast<Eigen::Index>(i)).transpose();
      const Eigen::Vector2d m1 = M.row(static_cast<Eigen::Index>(next)).transpose();
      tangents_.push_back((points_[next] - points_[i]) / chord(i) - chord(i) * (2.0 * m0 + m1) / 6.0);
    }
    // Straight runs: waypoint i is in one when it and a neighbour on each side, or two on one side,
    // go straight on. A waypoint where two different runs meet is a corner the spline rounds.
    const auto straight_on = [&](size_t a, size_t b, size_t c) {
      const Eigen::Vector2d ab = points_[b] - points_[a], bc = points_[c] - points_[b];
      const double cross = ab.x() * bc.y() - ab.y() * bc.x();
      return std::abs(cross) <= 1e-9 * ab.norm() * bc.norm() && ab.dot(bc) > 0.0;
    };
    for (size_t i = 0; i < n; ++i) {
      const size_t p1 = (i + n - 1) % n, p2 = (i + n - 2) % n, n1 = (i + 1) % n, n2 = (i + 2) % n;
      const bool through = straight_on(p1, i, n1);
      const bool run_in = straight_on(p2, p1, i), run_out = straight_on(i, n1, n2);
      if (through || (run_in != run_out)) {
        const Eigen::Vector2d along = through || run_in ? points_[i] - points_[p1] : points_[n1] - points_[i];
        tangents_[i] = along.normalized();
      }
    }
    for (size_t i = 0; i < n; ++i) chords_.push_back(chord(i));

    // Arc length: each segment in kPieces pieces of Gauss-Legendre quadrature.
    arc_at_piece_.push_back(0.0);
    for (size_t i = 0; i < n; ++i)
      for (int k = 0; k < kPieces; ++k) {
        const double u0 = chords_[i] * k / kPieces, u1 = chords_[i] * (k + 1) / kPieces;
        arc_at_piece_.push_back(arc_at_piece_.back() + segment_arc_length(i, u0, u1));
      }
    length_m_ = arc_at_piece_.back();

    Eigen::Vector2d lo = points_[0], hi = points_[0];
    for (const auto& q : points_) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    size_m_ = p.size_m > 0.0 ? p.size_m : 0.5 * (hi - lo).maxCoeff();
  }

  ReferenceSample sample(double t_s) const override {
    const double speed = length_m_ / period_s_;
    double s = std::fmod(speed * t_s, length_m_);
    if (s < 0.0) s += length_m_;
    // The piece holding arc length s, then Newton on the segment's parameter u.
    size_t piece = static_cast<size_t>(std::upper_bound(arc_at_piece_.begin(), arc_at_piece_.end(), s) -
                                       arc_at_piece_.begin());
    piece = std::min(std::max<size_t>(piece, 1), arc_at_piece_.size() - 1) - 1;
    const size_t i = piece / kPieces;
    const double u0 = chords_[i] * static_cast<double>(piece % kPieces) / kPieces;
    const double u1 = chords_[i] * static_cast<double>(piece % kPieces + 1) / kPieces;
    const double want = s - arc_at_piece_[piece];
    const double piece_arc = arc_at_piece_[piece + 1] - arc_at_piece_[piece];
    double u = u0 + (u1 - u0) * (piece_arc > 0.0 ? want / piece_arc : 0.0);
    for (int iter = 0; iter < 8; ++iter) {
      const double step = (segment_arc_length(i, u0, u) - want) / derivatives(i, u).d1.norm();
      u = std::clamp(u - step, u0, u1);
      if (std::abs(step) < 1e-13 * (1.0 + chords_[i])) break;
    }
    // Time derivatives: du/dt = v / |p'|, d2u/dt2 = -v^2 (p' . p'') / |p'|^4.
    const Hermite h = derivatives(i, u);
    const double norm = h.d1.norm();
    const double du = speed / norm, ddu = -speed * speed * h.d1.dot(h.d2) / (norm * norm * norm * norm);
    const Eigen::Vector2d vel = h.d1 * du, acc = h.d2 * du * du + h.d1 * ddu;
    ReferenceSample out;
    out.t = t_s;
    out.pose.x = h.p.x();
    out.pose.y = h.p.y();
    fill_motion(vel.x(), vel.y(), acc.x(), acc.y(), out);
    return out;
  }
  double size_m() const override { return size_m_; }
  double path_time_scale_s() const override { return period_s_; }

 private:
  static constexpr int kPieces = 16;  // quadrature pieces per segment: below 1e-12 m of arc length

  struct Hermite {
    Eigen::Vector2d p, d1, d2;  // position and its first two derivatives in u
  };
  // The cubic Hermite segment i at u in [0, chord_i], from its end points and tangents.
  Hermite derivatives(size_t i, double u) const {
    const size_t next = (i + 1) % points_.size();
    const double h = chords_[i], x = u / h;
    const Eigen::Vector2d& p0 = points_[i];
    const Eigen::Vector2d& p1 = points_[next];
    const Eigen::Vector2d m0 = tangents_[i] * h, m1 = tangents_[next] * h;  // d/dx = h d/du
    const double x2 = x * x, x3 = x2 * x;
    Hermite out;
    out.p = (2 * x3 - 3 * x2 + 1) * p0 + (x3 - 2 * x2 + x) * m0 + (-2 * x3 + 3 * x2) * p1 + (x3 - x2) * m1;
    out.d1 = ((6 * x2 - 6 * x) * p0 + (3 * x2 - 4 * x + 1) * m0 + (-6 * x2 + 6 * x) * p1 + (3 * x2 - 2 * x) * m1) / h;
    out.d2 = ((12 * x - 6) * p0 + (6 * x - 4) * m0 + (-12 * x + 6) * p1 + (6 * x - 2) * m1) / (h * h);
    return out;
  }
  // Arc length of segment i between u = a and u = b (5-point Gauss-Legendre).
  double segment_arc_length(size_t i, double a, double b) const {
    static constexpr double kX[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                                     0.9061798459386640};
    static constexpr double kW[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                                     0.2369268850561891, 0.2369268850561891};
    const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
    double sum = 0.0;
    for (int k = 0; k < 5; ++k) sum += kW[k] * derivatives(i, mid + half * kX[k]).d1.norm();
    return sum * half;
  }

  double period_s_;
  std::vector<Eigen::Vector2d> points_;
  std::vector<Eigen::Vector2d> tangents_;  // d/du at each waypoint (unit length along a straight run)
  std::vector<double> chords_;             // chord length of each segment: its u runs over [0, chord]
  std::vector<double> arc_at_piece_;       // arc length at the start of each quadrature piece, then the total
  double length_m_ = 0.0;
  double size_m_ = 1.0;
};

// (c(tau) - p) . c'(tau): half the derivative of the squared distance from p to the path.
double distance_slope(const Trajectory& path, double x_m, double y_m, double tau_s) {
  const ReferenceSample s = path.sample(tau_s);
  return ((s.pose.x - x_m) * std::cos(s.pose.theta) + (s.pose.y - y_m) * std::sin(s.pose.theta)) * s.twist.v;
}

double distance2(const Trajectory& path, double x_m, double y_m, double tau_s) {
  const ReferenceSample s = path.sample(tau_s);
  return (s.pose.x - x_m) * (s.pose.x - x_m) + (s.pose.y - y_m) * (s.pose.y - y_m);
}

std::vector<TrajectoryEntry> build_registry() {
  std::vector<TrajectoryEntry> entries;
  entries.push_back(TrajectoryEntry{
      "circle",
      "circle of given radius and centre, one lap per period",
      {
          ParamSpec::number("radius_m", 1.0, "m", "radius; also the base of the *_pct metrics")
              .greater_than(0)
              .at_most(kMaxWorldCoordinate_m),
          ParamSpec::number_list("center", NumberList{0.0, 0.0}, "m", "centre (x, y) in the world frame")
              .with_length(2)
              .world_coordinate(),
          ParamSpec::number("period_s", 200.0, "s",
                            "time for one lap; the reference speed is 2 pi radius / period")
              .greater_than(0),
          ParamSpec::string("direction", std::string("ccw"), "ccw (counter-clockwise) or cw")
              .one_of({"ccw", "cw"}),
          ParamSpec::number("start_phase_rad", 0.0, "rad",
                            "polar angle of the reference point at t = 0, measured from world x"),
      },
      {},
      [](const ParamSet& p) {
        CircleParams c;
        c.radius_m = p.number("radius_m");
        c.center_x_m = p.number_list("center")[0];
        c.center_y_m = p.number_list("center")[1];
        c.period_s = p.number("period_s");
        c.direction = p.string("direction") == "ccw" ? +1 : -1;
        c.start_phase_rad = p.number("start_phase_rad");
        return make_circle(c);
      }});
  entries.push_back(TrajectoryEntry{
      "line",
      "straight line at constant speed",
      {
          ParamSpec::number_list("start", NumberList{0.0, 0.0}, "m", "position (x, y) at t = 0")
              .with_length(2)
              .world_coordinate(),
          ParamSpec::number("heading_rad", 0.0, "rad", "direction of travel, from world x"),
          ParamSpec::number("speed_mps", 0.1, "m/s", "reference speed along the line").at_least(0).at_most(100),
          ParamSpec::number("size_m", 1.0, "m", "base of the *_pct metrics").greater_than(0).at_most(kMaxWorldCoordinate_m),
      },
      {},
      [](const ParamSet& p) {
        LineParams l;
        l.start_x_m = p.number_list("start")[0];
        l.start_y_m = p.number_list("start")[1];
        l.heading_rad = p.number("heading_rad");
        l.speed_mps = p.number("speed_mps");
        return std::unique_ptr<Trajectory>(new Line(l, p.number("size_m")));
      }});
  entries.push_back(TrajectoryEntry{
      "figure_eight",
      "figure eight (lemniscate of Gerono), one lap per period",
      {
          ParamSpec::number("half_width_m", 1.0, "m",
                            "a: the eight spans 2a along its axis and a across; also the base of the "
                            "*_pct metrics")
              .greater_than(0)
              .at_most(kMaxWorldCoordinate_m),
          ParamSpec::number_list("center", NumberList{0.0, 0.0}, "m", "crossing point (x, y) in the world frame")
              .with_length(2)
              .world_coordinate(),
          ParamSpec::number("rotation_rad", 0.0, "rad", "direction of the eight's long axis, from world x"),
          ParamSpec::number("period_s", 200.0, "s",
                            "time for one lap (both lobes); the peak speed is about 2 pi a sqrt(2) / period")
              .greater_than(0),
          ParamSpec::number("start_phase_rad", 0.0, "rad",
                            "curve parameter at t = 0; 0 starts at the crossing point"),
      },
      {},
      [](const ParamSet& p) {
        FigureEightParams f;
        f.half_width_m = p.number("half_width_m");
        f.center_x_m = p.number_list("center")[0];
        f.center_y_m = p.number_list("center")[1];
        f.rotation_rad = p.number("rotation_rad");
        f.period_s = p.number("period_s");
        f.start_phase_rad = p.number("start_phase_rad");
        return make_figure_eight(f);
      }});
  entries.push_back(TrajectoryEntry{
      "waypoints",
      "smooth closed path through waypoints (periodic cubic spline, straight along collinear waypoints), "
      "one lap per period at constant speed",
      {
          ParamSpec::number_matrix("points",
                                   NumberMatrix{{1.0, 0.0}, {0.4, 0.8}, {-0.6, 0.6}, {-1.0, -0.3}, {0.1, -0.8}},
                                   "m", "waypoints [x, y] in order; the path closes from the last to the first")
              .with_shape(-1, 2)
              .world_coordinate(),
          ParamSpec::number("period_s", 200.0, "s", "time for one lap; the speed is the path's length / period")
              .greater_than(0),
          ParamSpec::number("size_m", 0.0, "m",
                            "base of the *_pct metrics; 0 takes half the larger side of the waypoints' "
                            "bounding box")
              .at_least(0),
      },
      [](const ParamSet& p) -> std::string {
        const auto& pts = p.number_matrix("points");
        if (pts.size() < 3) return "points: expected at least 3 waypoints, got " + std::to_string(pts.size());
        for (size_t i = 0; i < pts.size(); ++i) {
          const auto& a = pts[i];
          const auto& b = pts[(i + 1) % pts.size()];
          if (std::hypot(b[0] - a[0], b[1] - a[1]) <= 1e-9)
            return "points: waypoints " + std::to_string(i) + " and " + std::to_string((i + 1) % pts.size()) +
                   " coincide (the path closes from the last to the first)";
        }
        // A waypoint where the path goes back along the line it came on is a cusp: a smooth curve
        // through it stops there, so its speed (and the reference's heading) is 0/0. Refused
        // rather than rounded: the route type turns back through a corner radius instead.
        for (size_t i = 0; i < pts.size(); ++i) {
          const auto& a = pts[(i + pts.size() - 1) % pts.size()];
          const auto& b = pts[i];
          const auto& c = pts[(i + 1) % pts.size()];
          const double ux = b[0] - a[0], uy = b[1] - a[1], wx = c[0] - b[0], wy = c[1] - b[1];
          if (std::abs(ux * wy - uy * wx) <= 1e-9 * std::hypot(ux, uy) * std::hypot(wx, wy) && ux * wx + uy * wy < 0.0)
            return "points: waypoint " + std::to_string(i) + " at " + format_value(NumberList{b[0], b[1]}) +
                   " turns the path back along the line it came on (a cusp the spline cannot pass at speed); "
                   "move it off that line or leave it out";
        }
        return "";
      },
      [](const ParamSet& p) {
        WaypointsParams w;
        for (const auto& row : p.number_matrix("points")) w.points_m.emplace_back(row[0], row[1]);
        w.period_s = p.number("period_s");
        w.size_m = p.number("size_m");
        return make_waypoints(w);
      }});
  entries.push_back(route_entry());
  return entries;
}

}  // namespace

double local_closest_time(const Trajectory& path, double x_m, double y_m, double hint_s, double half_window_s) {
  constexpr int kIntervals = 16;
  const double step = 2.0 * half_window_s / kIntervals;
  double center = hint_s;
  int best = 0;
  for (int attempt = 0; attempt < 8; ++attempt) {
    double best_d2 = 0.0;
    for (int i = 0; i <= kIntervals; ++i) {
      const double d2 = distance2(path, x_m, y_m, center - half_window_s + i * step);
      if (i == 0 || d2 < best_d2) {
        best = i;
        best_d2 = d2;
      }
    }
    if (best != 0 && best != kIntervals) break;
    center += (best == 0 ? -1.0 : 1.0) * half_window_s;  // the minimum lies beyond the window's edge
  }
  const double t_best = center - half_window_s + best * step;
  if (best == 0 || best == kIntervals) return t_best;
  double lo = t_best - step, hi = t_best + step;
  double g_lo = distance_slope(path, x_m, y_m, lo), g_hi = distance_slope(path, x_m, y_m, hi);
  if (!(g_lo < 0.0 && g_hi > 0.0)) return t_best;
  // Illinois regula falsi: superlinear, and the bracket always holds the root.
  int side = 0;
  for (int it = 0; it < 100 && hi - lo > 1e-10; ++it) {
    const double t = (lo * g_hi - hi * g_lo) / (g_hi - g_lo);
    const double g = distance_slope(path, x_m, y_m, t);
    if (g == 0.0) return t;
    if (g < 0.0) {
      lo = t;
      g_lo = g;
      if (side == -1) g_hi *= 0.5;
      side = -1;
    } else {
      hi = t;
      g_hi = g;
      if (side == +1) g_lo *= 0.5;
      side = +1;
    }
  }
  return 0.5 * (lo + hi);
}

double Trajectory::closest_time(double x_m, double y_m, double hint_s) const {
  return local_closest_time(*this, x_m, y_m, hint_s, path_time_scale_s() / 8.0);
}

double Trajectory::arc_length(double t0_s, double t1_s) const {
  // Composite 5-point Gauss-Legendre on pieces of at most scale / 256: the speed is smooth (C1
  // across a spline's knots), so the rule's error is far below a micrometre.
  static const double kNode[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                                  0.9061798459386640};
  static const double kWeight[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                                    0.2369268850561891};
  if (t1_s == t0_s) return 0.0;
  const double span = t1_s - t0_s;
  const int pieces = std::max(1, static_cast<int>(std::ceil(std::abs(span) / (path_time_scale_s() / 256.0))));
  const double h = span / pieces;
  double sum = 0.0;
  for (int k = 0; k < pieces; ++k) {
    const double mid = t0_s + (k + 0.5) * h;
    for (int i = 0; i < 5; ++i) sum += kWeight[i] * sample(mid + 0.5 * h * kNode[i]).twist.v;
  }
  return 0.5 * h * sum;
}

std::unique_ptr<Trajectory> make_circle(const CircleParams& p) { return std::make_unique<Circle>(p); }
std::unique_ptr<Trajectory> make_line(const LineParams& p) { return std::make_unique<Line>(p, 1.0); }
std::unique_ptr<Trajectory> make_figure_eight(const FigureEightParams& p) {
  return std::make_unique<FigureEight>(p);
}
std::unique_ptr<Trajectory> make_waypoints(const WaypointsParams& p) { return std::make_unique<Waypoints>(p); }

const std::vector<TrajectoryEntry>& trajectory_registry() {
  static const std::vector<TrajectoryEntry> registry = build_registry();
  return registry;
}

const TrajectoryEntry* find_trajectory(const std::string& name) {
  for (const auto& e : trajectory_registry())
    if (e.name == name) return &e;
  return nullptr;
}

}  // namespace trackbench
