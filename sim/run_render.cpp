#include "sim/run_render.h"

#include <cmath>

namespace trackbench {

namespace {

render::VisualShape to_shape(const VisualElement& v, int link) {
  render::VisualShape s;
  s.link = link;
  s.origin = v.origin;
  s.rgba = v.rgba;
  switch (v.geometry.kind) {
    case Geometry::Kind::kBox:
      s.kind = render::VisualShape::Kind::kBox;
      s.size = v.geometry.box_size;
      break;
    case Geometry::Kind::kCylinder:
      s.kind = render::VisualShape::Kind::kCylinder;
      s.size = Eigen::Vector3d(v.geometry.radius_m, v.geometry.radius_m, v.geometry.length_m);
      break;
    case Geometry::Kind::kSphere:
      s.kind = render::VisualShape::Kind::kSphere;
      s.size = Eigen::Vector3d::Constant(v.geometry.radius_m);
      break;
    case Geometry::Kind::kMesh: {
      // The renderer draws a mesh fitted into its bounds' box (render/scene.h): the box of the
      // unscaled bounds times the scale, signed, so that a mirroring scale mirrors the drawing.
      const Eigen::AlignedBox3d bounds = v.geometry.mesh->bounds();
      s.kind = render::VisualShape::Kind::kMesh;
      s.mesh = v.geometry.mesh;
      const Eigen::Vector3d extent = (bounds.sizes().array() > 0.0).select(bounds.sizes(), 1.0);
      s.size = extent.cwiseProduct(v.geometry.mesh_scale);
      s.origin = v.origin * Eigen::Translation3d(bounds.center().cwiseProduct(v.geometry.mesh_scale));
      break;
    }
  }
  return s;
}

// The reference drawn as a poly-line: one point per 0.05 s of the run (and at least 200).
std::vector<Eigen::Vector2d> reference_polyline(const Trajectory& trajectory, double duration_s) {
  const int n = std::max(200, static_cast<int>(std::ceil(duration_s / 0.05)));
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(n + 1);
  for (int i = 0; i <= n; ++i) {
    const Pose2 p = trajectory.sample(duration_s * i / n).pose;
    pts.emplace_back(p.x, p.y);
  }
  return pts;
}

}  // namespace

render::RobotVisual robot_visual(const RobotModel& model) {
  render::RobotVisual visual;
  for (std::size_t li = 0; li < model.links.size(); ++li) {
    visual.link_names.push_back(model.links[li].name);
    for (const auto& v : model.links[li].visuals) visual.shapes.push_back(to_shape(v, static_cast<int>(li)));
  }
  return visual;
}

render::GroundVisual ground_visual(const Ground& ground) {
  render::GroundVisual visual;
  visual.gradient = Eigen::Vector2d(ground.height_at(1.0, 0.0), ground.height_at(0.0, 1.0));
  for (const auto& box : ground.boxes)
    visual.boxes.push_back({box.size_m, ground.box_pose(box), ground.box_footprint(box)});
  return visual;
}

RunFrames::RunFrames(const Scenario& scenario, const Trajectory& trajectory, const std::string& out_dir)
    : recorder_(std::make_unique<render::RunRecorder>(render::render_settings_from(scenario.render),
                                                      robot_visual(scenario.robot),
                                                      reference_polyline(trajectory, scenario.duration_s), out_dir,
                                                      scenario.name)),
      ground_(ground_visual(scenario.physics.ground)) {
  driven_.emplace_back(scenario.initial_pose.x, scenario.initial_pose.y);
  driven_t_.push_back(0.0);
}

render::SceneFrame RunFrames::frame_of(const Simulation& sim, double t_s) const {
  render::SceneFrame frame;
  frame.t_s = t_s;
  if (sim.bullet()) frame.link_poses = sim.bullet()->world().link_poses();
  frame.driven_path = driven_;
  frame.driven_t_s = driven_t_;
  frame.ground = ground_;
  return frame;
}

void RunFrames::start(const Simulation& sim) {
  if (recorder_->frame_due(0.0)) recorder_->add_frame(frame_of(sim, 0.0));
}

void RunFrames::after_tick(const Simulation& sim, const TickRecord& rec) {
  (void)rec;  // the record holds the pose at the tick's start; a frame shows the world after it
  if (sim.bullet()) {
    const Pose2 p = sim.bullet()->world().pose();
    driven_.emplace_back(p.x, p.y);
    driven_t_.push_back(sim.time_s());
  }
  const double t = sim.time_s();  // the world now stands at the end of the tick
  if (recorder_->frame_due(t)) recorder_->add_frame(frame_of(sim, t));
}

render::RecorderSummary RunFrames::finish(const Simulation& sim) { return recorder_->finish(frame_of(sim, sim.time_s())); }

}  // namespace trackbench
