#include "core/trajectory.h"

#include <cmath>

#include "core/kinematics.h"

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

 private:
  LineParams p_;
  double size_m_;
};

std::vector<TrajectoryEntry> build_registry() {
  std::vector<TrajectoryEntry> entries;
  entries.push_back(TrajectoryEntry{
      "circle",
      "circle of given radius and centre, one lap per period",
      {
          ParamSpec::number("radius_m", 1.0, "m", "radius; also the base of the *_pct metrics").greater_than(0),
          ParamSpec::number_list("center", NumberList{0.0, 0.0}, "m", "centre (x, y) in the world frame")
              .with_length(2),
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
          ParamSpec::number_list("start", NumberList{0.0, 0.0}, "m", "position (x, y) at t = 0").with_length(2),
          ParamSpec::number("heading_rad", 0.0, "rad", "direction of travel, from world x"),
          ParamSpec::number("speed_mps", 0.1, "m/s", "reference speed along the line").at_least(0),
          ParamSpec::number("size_m", 1.0, "m", "base of the *_pct metrics").greater_than(0),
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
  return entries;
}

}  // namespace

std::unique_ptr<Trajectory> make_circle(const CircleParams& p) { return std::make_unique<Circle>(p); }
std::unique_ptr<Trajectory> make_line(const LineParams& p) { return std::make_unique<Line>(p, 1.0); }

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
