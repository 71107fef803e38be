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

// Periodic cubic spline through (s_i, y_i), i = 0..n-1, closing at s_n = perimeter with y_n = y_0:
// the second derivatives M_i solve the cyclic system
//     h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 ((y_{i+1} - y_i) / h_i - (y_i - y_{i-1}) / h_{i-1}).
class Waypoints final : public Trajectory {
 public:
  explicit Waypoints(const WaypointsParams& p) : period_s_(p.period_s) {
    const size_t n = p.points_m.size();
    if (n < 3) throw std::invalid_argument("waypoints: expected at least 3 points, got " + std::to_string(n));
    if (!(p.period_s > 0.0)) throw std::invalid_argument("waypoints: period_s must be > 0");
    knots_.assign(n + 1, 0.0);
    for (size_t i = 0; i < n; ++i) {
      const auto& a = p.points_m[i];
      const auto& b = p.points_m[(i + 1) % n];
      const double h = std::hypot(b.first - a.first, b.second - a.second);
      if (!(h > 1e-9))
        throw std::invalid_argument("waypoints: points " + std::to_string(i) + " and " +
                                    std::to_string((i + 1) % n) + " coincide");
      knots_[i + 1] = knots_[i] + h;
      x_.push_back(a.first);
      y_.push_back(a.second);
    }
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
    Eigen::MatrixXd rhs(static_cast<Eigen::Index>(n), 2);
    for (size_t i = 0; i < n; ++i) {
      const size_t prev = (i + n - 1) % n, next = (i + 1) % n;
      const double h_prev = step(prev), h = step(i);
      const auto r = static_cast<Eigen::Index>(i);
      A(r, static_cast<Eigen::Index>(prev)) += h_prev;
      A(r, r) += 2.0 * (h_prev + h);
      A(r, static_cast<Eigen::Index>(next)) += h;
      rhs(r, 0) = 6.0 * ((x_[next] - x_[i]) / h - (x_[i] - x_[prev]) / h_prev);
      rhs(r, 1) = 6.0 * ((y_[next] - y_[i]) / h - (y_[i] - y_[prev]) / h_prev);
    }
    // Strictly diagonally dominant, so LU without pivoting trouble; n is small.
    const Eigen::MatrixXd M = A.partialPivLu().solve(rhs);
    for (size_t i = 0; i < n; ++i) {
      mx_.push_back(M(static_cast<Eigen::Index>(i), 0));
      my_.push_back(M(static_cast<Eigen::Index>(i), 1));
    }
    double min_x = x_[0], max_x = x_[0], min_y = y_[0], max_y = y_[0];
    for (size_t i = 0; i < n; ++i) {
      min_x = std::min(min_x, x_[i]);
      max_x = std::max(max_x, x_[i]);
      min_y = std::min(min_y, y_[i]);
      max_y = std::max(max_y, y_[i]);
    }
    size_m_ = p.size_m > 0.0 ? p.size_m : 0.5 * std::max(max_x - min_x, max_y - min_y);
  }

  ReferenceSample sample(double t_s) const override {
    const double perimeter = knots_.back();
    const double rate = perimeter / period_s_;  // ds/dt [m/s]
    double s = std::fmod(rate * t_s, perimeter);
    if (s < 0.0) s += perimeter;
    const size_t n = x_.size();
    size_t i = static_cast<size_t>(std::upper_bound(knots_.begin(), knots_.end(), s) - knots_.begin());
    i = std::min(std::max<size_t>(i, 1), n) - 1;
    const double h = step(i), tau = s - knots_[i];
    const size_t next = (i + 1) % n;
    double px, dpx, ddpx, py, dpy, ddpy;
    eval(x_[i], x_[next], mx_[i], mx_[next], h, tau, px, dpx, ddpx);
    eval(y_[i], y_[next], my_[i], my_[next], h, tau, py, dpy, ddpy);
    ReferenceSample out;
    out.t = t_s;
    out.pose.x = px;
    out.pose.y = py;
    fill_motion(dpx * rate, dpy * rate, ddpx * rate * rate, ddpy * rate * rate, out);
    return out;
  }
  double size_m() const override { return size_m_; }
  double path_time_scale_s() const override { return period_s_; }

 private:
  double step(size_t i) const { return knots_[i + 1] - knots_[i]; }
  // Value and first two derivatives (in s) of the cubic on one segment.
  static void eval(double y0, double y1, double m0, double m1, double h, double tau, double& y, double& dy,
                   double& ddy) {
    const double u = h - tau;
    const double c0 = y0 / h - m0 * h / 6.0, c1 = y1 / h - m1 * h / 6.0;
    y = m0 * u * u * u / (6.0 * h) + m1 * tau * tau * tau / (6.0 * h) + c0 * u + c1 * tau;
    dy = -m0 * u * u / (2.0 * h) + m1 * tau * tau / (2.0 * h) - c0 + c1;
    ddy = m0 * u / h + m1 * tau / h;
  }

  double period_s_;
  std::vector<double> knots_;  // chord-length parameter at each waypoint, then the perimeter
  std::vector<double> x_, y_, mx_, my_;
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
      "smooth closed path through waypoints (periodic cubic spline), one lap per period",
      {
          ParamSpec::number_matrix("points",
                                   NumberMatrix{{1.0, 0.0}, {0.4, 0.8}, {-0.6, 0.6}, {-1.0, -0.3}, {0.1, -0.8}},
                                   "m", "waypoints [x, y] in order; the path closes from the last to the first")
              .with_shape(-1, 2)
              .world_coordinate(),
          ParamSpec::number("period_s", 200.0, "s", "time for one lap; the speed is about perimeter / period")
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
