// `robot:`: the URDF, its wheels and casters (named by the scenario, or found in the URDF), and
// what the controllers are told of the wheels.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/error.h"
#include "sim/package_path.h"
#include "sim/robot_model.h"
#include "sim/scenario_sections.h"
#include "sim/sdf_model.h"

namespace trackbench {

namespace fs = std::filesystem;

namespace {

// 6 significant digits: a fitted wheel's radius from float vertices reads 0.06, not 0.0599999986.
std::string short_number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

std::string caster_kind_words(const Caster& c) {
  switch (c.kind) {
    case Caster::Kind::kSwivel: return c.swivel_joint >= 0 ? " (swivel)" : " (rolling, no swivel)";
    case Caster::Kind::kBall: return " (ball)";
    case Caster::Kind::kSlide: return " (sliding contact)";
  }
  return "";
}

}  // namespace

void load_robot_section(ParamSet& robot, const YAML::Node& root, const Source& src, Scenario& sc,
                        std::map<std::string, std::string>& resolved_notes) {
  const YAML::Node robot_node = child_of(root, "robot");
  const auto robot_key = [&](const char* k) { return child_of(robot_node, k); };
  sc.urdf_path = resolve_path(src, robot_key("urdf"), "robot.urdf", robot.string("urdf"));
  // package:// folders: the scenario's (relative to it; to where the command runs in --set), then
  // the environment's. scenario.resolved.yaml holds them all, so its run finds the same files.
  std::vector<std::string> package_dirs;
  if (robot.has("package_path")) {
    const bool from_command_line = src.overrides.count("robot.package_path") != 0;
    for (const std::string& dir : robot.string_list("package_path")) {
      const fs::path d(dir);
      const fs::path base = from_command_line ? fs::current_path() : fs::absolute(fs::path(src.file).parent_path());
      package_dirs.push_back((d.is_absolute() ? d : base / d).lexically_normal().string());
    }
  }
  const PackagePath packages = package_path_from_environment(package_dirs);
  // An SDF model (its root element <sdf>) through sdformat, into the same RobotModel.
  const bool sdf = is_sdf_file(sc.urdf_path);
  const PackagePath models = sdf ? model_path_from_environment() : PackagePath{};
  sc.robot = sdf ? load_sdf(sc.urdf_path, packages, models) : load_urdf(sc.urdf_path, packages);
  if (!sc.robot.lumped.empty()) {
    // Said in one line on stderr, and link by link in scenario.resolved.yaml.
    std::string names, each;
    for (const LumpedLink& l : sc.robot.lumped) {
      names += (names.empty() ? "" : ", ") + l.link;
      each += (each.empty() ? "" : ", ") + ("'" + l.link + "'" + (l.massless ? " (massless)" : "") + " into '" +
                                            l.into + "' by joint '" + l.joint + "'");
    }
    resolved_notes["robot.urdf"] = "lumped as Gazebo does (a link on a fixed joint, or without <inertial>, is one body "
                                   "with its parent): " + each;
    sc.notes.push_back("robot: " + std::to_string(sc.robot.lumped.size()) + " link(s) on fixed joints lumped into " +
                       "their parent as Gazebo does (" + names + "); scenario.resolved.yaml lists them");
  }
  // Written only when it matters (a package:// mesh, or the key given): a ROS_PACKAGE_PATH in
  // the environment does not belong in the resolved scenario of a robot without meshes.
  bool uses_packages = robot.has("package_path");
  const auto searched = [](const Geometry& g) {
    return g.mesh_uri.rfind("package://", 0) == 0 || g.mesh_uri.rfind("model://", 0) == 0;
  };
  for (const auto& link : sc.robot.links) {
    for (const auto& c : link.collisions) uses_packages = uses_packages || searched(c.geometry);
    for (const auto& v : link.visuals) uses_packages = uses_packages || searched(v.geometry);
  }
  if (uses_packages && !(packages.entries.empty() && models.entries.empty())) {
    // An SDF's model path (GZ_SIM_RESOURCE_PATH ...) after the package path: model://NAME is the
    // folder NAME in one of them, which robot.package_path finds as well.
    StringList all;
    for (const auto& e : packages.entries) all.push_back(e.dir);
    for (const auto& e : models.entries) all.push_back(e.dir);
    robot.set("package_path", all);
    if (packages.entries.size() > package_dirs.size() || !models.entries.empty())
      resolved_notes["robot.package_path"] =
          models.entries.empty() ? "with TRACKBENCH_PACKAGE_PATH and ROS_PACKAGE_PATH after the scenario's"
                                 : "with TRACKBENCH_PACKAGE_PATH and ROS_PACKAGE_PATH after the scenario's, then "
                                   "GZ_SIM_RESOURCE_PATH, IGN_GAZEBO_RESOURCE_PATH and GAZEBO_MODEL_PATH";
  }
  for (const auto& link : sc.robot.links)
    for (const auto& c : link.collisions)
      if (!c.fitted_from_mesh.empty())
        resolved_notes["robot.urdf"] += (resolved_notes["robot.urdf"].empty() ? "" : "; ") + ("link '" + link.name +
            "': its mesh collision is a cylinder fitted about the wheel axis, radius " +
            short_number(c.geometry.radius_m) + " m, length " + short_number(c.geometry.length_m) + " m");
  if (robot.has("left_wheel_joint") != robot.has("right_wheel_joint"))
    src.fail(robot_node.IsDefined() ? robot_node : root, robot.has("left_wheel_joint") ? "robot.right_wheel_joint" : "robot.left_wheel_joint",
             "name both wheel joints or neither (then they are found in the URDF)");
  bool skid_steer_found = false;
  if (!robot.has("left_wheel_joint")) {
    try {
      const DetectedWheels found = detect_wheel_joints(sc.robot);
      robot.set("left_wheel_joint", found.left);
      robot.set("right_wheel_joint", found.right);
      resolved_notes["robot.left_wheel_joint"] = resolved_notes["robot.right_wheel_joint"] = "found in the URDF";
      // Written only for a skid steer: a differential drive's resolved scenario stays as it was.
      if (!found.left_coupled.empty() && !robot.has("left_coupled_joints") && !robot.has("right_coupled_joints")) {
        robot.set("left_coupled_joints", StringList(found.left_coupled));
        robot.set("right_coupled_joints", StringList(found.right_coupled));
        resolved_notes["robot.left_coupled_joints"] = resolved_notes["robot.right_coupled_joints"] =
            "found in the URDF: a skid steer";
        skid_steer_found = true;
      }
    } catch (const ConfigError& e) {
      src.fail(robot_node.IsDefined() ? robot_node : root, "robot.left_wheel_joint", e.what());
    }
  }
  const auto coupled = [&](const char* key) { return robot.has(key) ? robot.string_list(key) : StringList{}; };
  try {
    sc.wheels = find_wheels(sc.robot, robot.string("left_wheel_joint"), robot.string("right_wheel_joint"),
                            coupled("left_coupled_joints"), coupled("right_coupled_joints"));
  } catch (const ConfigError& e) {
    // find_wheels names a coupled list in the messages about its joints.
    const std::string what = e.what();
    const char* key = what.find("(robot.right_coupled_joints)") != std::string::npos ? "robot.right_coupled_joints"
                      : what.find("(robot.left_coupled_joints)") != std::string::npos ? "robot.left_coupled_joints"
                                                                                       : "robot.left_wheel_joint";
    const YAML::Node at = robot_key(key + std::strlen("robot."));
    src.fail(at.IsDefined() ? at : (robot_key("left_wheel_joint").IsDefined() ? robot_key("left_wheel_joint") : robot_node),
             key, e.what());
  }
  if (sc.wheels.skid_steer()) {
    const double sides_m = 2.0 * sc.wheels.geometry.half_track_m;
    sc.effective_track_m = robot.has("effective_track_m") ? robot.number("effective_track_m") : sides_m;
    std::string wheels_said;
    if (skid_steer_found) {
      const auto names = [&](int first, const std::vector<WheelJoints::Coupled>& rest) {
        std::string out = "'" + sc.robot.joints[first].name + "'";
        for (const auto& c : rest) out += ", '" + sc.robot.joints[c.joint].name + "'";
        return out;
      };
      wheels_said = "a skid steer found in the URDF: left " + names(sc.wheels.left_joint, sc.wheels.left_coupled) +
                    ", right " + names(sc.wheels.right_joint, sc.wheels.right_coupled) +
                    " (each side's wheels take its command)";
    }
    if (!robot.has("effective_track_m")) {
      resolved_notes["robot.effective_track_m"] = "not given: the distance between the sides";
      sc.notes.push_back("robot: " + (wheels_said.empty() ? std::string("a skid steer") : wheels_said) +
                         "; robot.effective_track_m is not given, so the controllers and the kinematic plant use the "
                         "distance between its sides, " + short_number(sides_m) +
                         " m, but a skid steer turns slower than that says: measure it with "
                         "scenarios/skid_steer/measure_track.yaml and set robot.effective_track_m");
    } else if (!wheels_said.empty()) {
      sc.notes.push_back("robot: " + wheels_said + ", effective track " + short_number(sc.effective_track_m) + " m");
    }
  } else if (robot.has("effective_track_m")) {
    src.fail(robot_key("effective_track_m"), "robot.effective_track_m",
             "the robot is a differential drive (two driven wheels), whose track is the URDF's; the key is for a skid "
             "steer (robot.left_coupled_joints, robot.right_coupled_joints)");
  }
  if (robot.has("axle_midpoint")) {
    const NumberList& at = robot.number_list("axle_midpoint");
    sc.wheels.axle_midpoint = Eigen::Vector2d(at[0], at[1]);
  } else {
    robot.set("axle_midpoint", NumberList{sc.wheels.axle_midpoint.x(), sc.wheels.axle_midpoint.y()});
    resolved_notes["robot.axle_midpoint"] = "found in the URDF: the midpoint of the wheel joints";
  }
  if (!robot.has("caster_links")) {
    try {
      StringList found;
      for (const Caster& c : detect_casters(sc.robot, sc.wheels)) found.push_back(sc.robot.links[c.link].name);
      robot.set("caster_links", found);
      resolved_notes["robot.caster_links"] = found.empty() ? "no caster found in the URDF" : "found in the URDF";
      if (found.empty() && !sc.wheels.skid_steer())  // a skid steer stands on its wheels
        sc.notes.push_back("robot: no caster found in " + sc.urdf_path +
                           " (no other link's collision reaches the ground under the wheels): if the body rests on a "
                           "part, name its link in robot.caster_links");
    } catch (const ConfigError& e) {
      src.fail(robot_node.IsDefined() ? robot_node : root, "robot.caster_links", e.what());
    }
  }
  for (const std::string& name : robot.string_list("caster_links")) {
    try {
      sc.physics.casters.push_back(caster_named(sc.robot, sc.wheels, name));
    } catch (const ConfigError& e) {
      src.fail(robot_key("caster_links"), "robot.caster_links", e.what());
    }
  }
  {
    // Say which kind each caster is taken for, so a swivel taken for a ball is seen at once.
    std::string kinds;
    for (const Caster& c : sc.physics.casters)
      kinds += (kinds.empty() ? "" : ", ") + sc.robot.links[c.link].name +
               caster_kind_words(c);
    std::string& note = resolved_notes["robot.caster_links"];
    const bool found_here = !note.empty();
    if (note.empty()) note = "from the scenario";
    if (!kinds.empty()) note += ": " + kinds;
    // On stderr when taken by the ground-contact rule (a box, mesh or fixed wheel), which a user
    // may not expect; a ball or a swivel is said in scenario.resolved.yaml only, so that a run of
    // a classic robot keeps a silent stderr.
    bool by_contact = false;
    for (const Caster& c : sc.physics.casters)
      by_contact = by_contact || c.kind == Caster::Kind::kSlide || (c.kind == Caster::Kind::kSwivel && c.swivel_joint < 0);
    if (found_here && by_contact) sc.notes.push_back("robot: caster(s) found in the URDF: " + kinds);
  }

  // What the controllers are told of the wheels: the URDF's geometry unless the scenario gives its
  // own, which is warned about when it differs by more than 1 % and the scenario does not say so.
  {
    const DiffDriveGeometry urdf = sc.wheels.geometry;
    // A skid steer's track is its effective one, not the URDF's.
    const bool effective = sc.wheels.skid_steer();
    const auto nominal = [&](const char* key, double urdf_value, double scale, bool from_effective) {
      const std::string whose = from_effective ? "robot.effective_track_m" : "the URDF's";
      if (!robot.has(key)) {
        robot.set(key, urdf_value * scale);
        resolved_notes[std::string("robot.") + key] =
            !from_effective ? "from the URDF"
            : robot.has("effective_track_m") ? "from robot.effective_track_m"
                                             : "the distance between the sides: robot.effective_track_m is not given";
        return urdf_value;
      }
      const double given = robot.number(key) / scale;
      resolved_notes[std::string("robot.") + key] = "from the scenario; " + whose + " is " + format_value(urdf_value * scale) + " m";
      if (std::abs(given - urdf_value) > 0.01 * urdf_value && !robot.boolean("nominal_mismatch_intended"))
        sc.warnings.push_back(src.where(robot_key(key), std::string("robot.") + key) + ": robot." + key + ": " + format_value(given * scale) +
                              " m differs from " + whose + " " + format_value(urdf_value * scale) + " m by " +
                              format_value(std::round(1000.0 * std::abs(given / urdf_value - 1.0)) / 10.0) +
                              " %: the controllers are given the scenario's, the physics uses " +
                              (from_effective ? "its contacts" : "the URDF's") +
                              " (set robot.nominal_mismatch_intended: true if that is meant)");
      return given;
    };
    sc.wheels.geometry.wheel_radius_m = nominal("nominal_wheel_radius_m", urdf.wheel_radius_m, 1.0, false);
    sc.wheels.geometry.half_track_m =
        nominal("nominal_track_m", effective ? sc.effective_track_m / 2.0 : urdf.half_track_m, 2.0, effective);
  }

}

PhysicsSettings::Friction resolve_friction_model(ParamSet& physics, const WheelJoints& wheels,
                                                 std::map<std::string, std::string>& resolved_notes) {
  std::string model = physics.string("friction_model");
  if (model == "auto") {
    model = wheels.skid_steer() ? "pyramid" : "cone";
    physics.set("friction_model", model);
    resolved_notes["physics.friction_model"] = wheels.skid_steer() ? "auto: a skid steer's" : "auto: a differential drive's";
  }
  return model == "pyramid" ? PhysicsSettings::Friction::kPyramid : PhysicsSettings::Friction::kCone;
}

}  // namespace trackbench
