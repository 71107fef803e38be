// The one declaration of every scenario key: type, unit, default, rule and what it does. The
// loader validates against it, scenario.resolved.yaml is written in its order, and
// docs/scenario-keys.md is generated from it (`trackbench keys`).
#include <sstream>

#include "controllers/controller.h"
#include "core/trajectory.h"
#include "hil/bridge.h"
#include "render/settings.h"
#include "sim/scenario.h"
#include "sim/scenario_sections.h"

namespace trackbench {

namespace {

template <typename Entry>
std::vector<std::string> names_of(const std::vector<Entry>& registry) {
  std::vector<std::string> out;
  for (const auto& e : registry) out.push_back(e.name);
  return out;
}

// A section whose selector key picks an entry of a registry (trajectories, controllers, inner
// loops); the entry's own specs and cross-key check are the section's other keys.
template <typename Entry>
SectionSpec selected_section(std::string name, std::string doc, std::string selector, std::string default_choice,
                             const std::vector<Entry>& registry, const Entry* (*find)(const std::string&)) {
  SectionSpec section{std::move(name), std::move(doc), {}, std::move(selector), std::move(default_choice),
                      names_of(registry), {}, {}, {}};
  section.keys_for = [find](const std::string& choice) -> const std::vector<ParamSpec>* {
    const Entry* e = find(choice);
    return e ? &e->params : nullptr;
  };
  section.check_for = [find](const std::string& choice) -> ParamSetCheck {
    const Entry* e = find(choice);
    return e ? e->check : ParamSetCheck{};
  };
  return section;
}

std::vector<SectionSpec> build_schema() {
  std::vector<SectionSpec> s;

  s.push_back({"", "Top-level keys.",
               {
                   ParamSpec::string("name", std::nullopt, "run name; defaults to the file name without .yaml")
                       .optional_key(),
                   ParamSpec::string("description", std::nullopt, "free text, copied to the outputs").optional_key(),
                   ParamSpec::integer("seed", 1, "seed of the one random generator of the run (noise, faults)")
                       .at_least(0),
                   ParamSpec::number("duration_s", 60.0, "s",
                                     "simulated time; a whole number of control periods")
                       .greater_than(0)
                       .at_most(86400),
               },
               "", "", {}, {}, {}, {}});

  s.push_back({"robot", "The robot model.",
               {
                   ParamSpec::string("urdf", std::string("models/diffbot.urdf"),
                                     "URDF file, or an SDF model (a Gazebo model's model.sdf: a file whose root "
                                     "element is <sdf>, read with sdformat; its model://NAME meshes are found "
                                     "through the package path, then GZ_SIM_RESOURCE_PATH, "
                                     "IGN_GAZEBO_RESOURCE_PATH and GAZEBO_MODEL_PATH; docs/physics.md, \"SDF "
                                     "models\"); relative paths are tried against the scenario's folder, then the "
                                     "trackbench data folder"),
                   ParamSpec::string_list("package_path", std::nullopt,
                                     "folders where the URDF's package://NAME/... (an SDF's model://NAME/...) "
                                     "meshes are looked for, "
                                     "in order, before TRACKBENCH_PACKAGE_PATH and ROS_PACKAGE_PATH; "
                                     "relative ones are relative to the scenario's folder (to the working "
                                     "folder in --set). NAME is a folder NAME in one of them, or a folder up to 3 "
                                     "levels below whose package.xml says <name>NAME</name> (docs/physics.md)")
                       .optional_key(),
                   ParamSpec::string("left_wheel_joint", std::nullopt,
                                     "continuous joint of the left wheel (axis along the root's y); when not "
                                     "given, found in the URDF: the two continuous or revolute joints from the "
                                     "root about its y axis to links with a round collision")
                       .optional_key(),
                   ParamSpec::string("right_wheel_joint", std::nullopt,
                                     "continuous joint of the right wheel; found in the URDF with the left one "
                                     "when not given")
                       .optional_key(),
                   ParamSpec::string_list("left_coupled_joints", std::nullopt,
                                          "a skid steer's other driven wheels on the left (Jackal, Husky: the "
                                          "rear one): each takes the left command, as left_wheel_joint does, "
                                          "whose speed is the side's measured one. When the wheel joints are not "
                                          "given, found in the URDF: four or six wheel joints of one radius, half "
                                          "on each side, are a skid steer whose front wheels are the wheel joints "
                                          "(docs/physics.md)")
                       .optional_key(),
                   ParamSpec::string_list("right_coupled_joints", std::nullopt,
                                          "the same for the right side")
                       .optional_key(),
                   ParamSpec::number("effective_track_m", std::nullopt, "m",
                                     "a skid steer's effective track: the one that makes the kinematics' turn rate, "
                                     "r (wr - wl) / track, true of the robot; larger than the distance between its "
                                     "sides, because its wheels skid sideways when it turns. The controllers are "
                                     "given it (unless nominal_track_m says otherwise) and the kinematic plant turns "
                                     "with it; on the Bullet plant the turning comes from the contacts. Measure it "
                                     "with scenarios/skid_steer/measure_track.yaml (metric effective_track_m). When "
                                     "not given, the distance between the sides, with a note on stderr. Only for a "
                                     "skid steer")
                       .greater_than(0)
                       .at_most(20)
                       .optional_key(),
                   ParamSpec::string_list("caster_links", std::nullopt,
                                          "links besides the wheels that carry the chassis ([] for none): a "
                                          "ball caster (any link with a sphere collision) gets "
                                          "physics.caster_friction; a swivel caster (a wheel on a horizontal "
                                          "joint below a vertical one) rolls with physics.wheel_friction. When "
                                          "not given, found in the URDF: swivel casters by their joints, then "
                                          "links with a sphere collision")
                       .at_most_names(2)
                       .optional_key(),
                   ParamSpec::number_list("axle_midpoint", std::nullopt, "m",
                                          "[x, y] in the root link's frame: the point whose pose the "
                                          "controllers observe, the metrics measure and initial_pose places; "
                                          "when not given, the midpoint of the wheel joints' origins (a skid "
                                          "steer's: the mean of every driven wheel joint's)")
                       .with_length(2)
                       .at_least(-10)
                       .at_most(10)
                       .optional_key(),
                   ParamSpec::number("nominal_wheel_radius_m", std::nullopt, "m",
                                     "the wheel radius the controllers, the wheel-speed conversion and the "
                                     "odometry are given (the physics always uses the URDF's); when not given, "
                                     "the URDF's")
                       .greater_than(0)
                       .at_most(10)
                       .optional_key(),
                   ParamSpec::number("nominal_track_m", std::nullopt, "m",
                                     "the distance between the wheels the controllers and the odometry are "
                                     "given; when not given, the URDF's (a skid steer's: robot.effective_track_m)")
                       .greater_than(0)
                       .at_most(20)
                       .optional_key(),
                   ParamSpec::boolean("nominal_mismatch_intended", false,
                                      "a nominal wheel radius or track more than 1 % from the URDF's is warned "
                                      "about at load (a typo there biases every result); true says the "
                                      "mismatch is the point (a mis-calibrated controller)"),
               },
               "", "", {}, {}, {}, {}});

  s.push_back({"motor", "The per-wheel discrete motor model x(k+1) = G x + H u, y = C x + D u.",
               {
                   ParamSpec::string("model", std::string("models/motor_paper.yaml"),
                                     "motor model file: discrete (G, H, C, D, Ts_s), continuous (A, B, C, D), "
                                     "second_order (wn_radps, zeta, dc_gain) or dc_motor (R, L, Kt, Ke, J, b, "
                                     "gear ratio, voltage limit), docs/identification.md; the keys below "
                                     "override its discrete model"),
                   ParamSpec::number_matrix("G", std::nullopt, "", "state matrix, n x n").optional_key(),
                   ParamSpec::number_list("H", std::nullopt, "", "input matrix, n numbers").optional_key(),
                   ParamSpec::number_list("C", std::nullopt, "",
                                          "output row, n numbers; [1, 0] reads state 1 as the wheel speed")
                       .optional_key(),
                   ParamSpec::number("D", std::nullopt, "", "feed-through").optional_key(),
                   ParamSpec::number("Ts_s", std::nullopt, "s",
                                     "sample time; a model at another period is converted to control.period_s "
                                     "(matrix logarithm, then zero-order hold), or refused with the reason")
                       .greater_than(0)
                       .optional_key(),
                   ParamSpec::number("max_torque_Nm", std::nullopt, "N m",
                                     "torque limit of each wheel's joint velocity motor; when not given, the "
                                     "smaller <limit effort> of the URDF's wheel joints, or 2 N m when they "
                                     "give none (scenario.resolved.yaml says which). 2 N m gives the "
                                     "2.95 kg robot about 11 m/s^2 of traction on two wheels, more than the "
                                     "friction (mu = 1) can pass, so wheels can slip in hard reversals; "
                                     "5 N m pitches the robot forward by about 9 degrees")
                       .greater_than(0)
                       .optional_key(),
                   ParamSpec::boolean("allow_unstable", false,
                                      "run a motor model whose G has an eigenvalue of modulus >= 1 (its speed "
                                      "grows without bound and the run ends non-finite); refused unless true"),
               },
               "", "", {}, {}, {}, {}});

  s.push_back({"physics", "Bullet settings. Each default was chosen by measurement (docs/physics.md).",
               {
                   ParamSpec::integer("substeps", 10,
                                      "physics steps per control period: 10 gives 1 ms steps, 11 steps per "
                                      "oscillation period of the 87.7 rad/s motor mode and stiff enough "
                                      "wheel contacts; 4 (2.5 ms) already drifts 0.3 % more")
                       .at_least(1)
                       .at_most(1000),
                   ParamSpec::integer("solver_iterations", 50,
                                      "constraint solver iterations per step; 10 lets the wheels run "
                                      "0.1-0.2 % fast and unevenly (a slow heading drift), 50 removes it")
                       .at_least(1)
                       .at_most(1000),
                   ParamSpec::number("gravity_mps2", 9.81, "m/s^2",
                                     "gravity along -z; at most 100 (about 10 g: Jupiter's is 24.8), beyond which no "
                                     "floor a robot drives on is modelled and the contacts tuned at 9.81 are meaningless")
                       .greater_than(0)
                       .at_most(100),
                   ParamSpec::number("ground_friction", 1.0, "",
                                     "Coulomb friction of the ground; Bullet multiplies it by the link's")
                       .at_least(0),
                   ParamSpec::number("wheel_friction", 1.0, "", "friction of the wheels (rubber on floor ~ 1)")
                       .at_least(0),
                   ParamSpec::number("caster_friction", 0.0, "",
                                     "friction of the caster; 0 because a free caster barely drags "
                                     "(0.1 already costs 0.4 % of distance)")
                       .at_least(0),
                   ParamSpec::number("body_friction", 0.5, "", "friction of every other link").at_least(0),
                   ParamSpec::string("wheel_collision", std::string("sphere"),
                                     "sphere: a sphere of the wheel radius (contact exactly under the wheel "
                                     "centre); urdf: the URDF's cylinder (contact jumps between rim edges)")
                       .one_of({"sphere", "urdf"}),
                   ParamSpec::string("mesh_collision", std::string("hull"),
                                     "a URDF mesh collision (but a wheel's, always a cylinder fitted about "
                                     "its axle): hull: its convex hull (reduced to about 42 points above 100); "
                                     "box: the box of its axis-aligned bounds, cheaper and cruder")
                       .one_of({"hull", "box"}),
                   ParamSpec::string("friction_model", std::string("auto"),
                                     "how the solver bounds a contact's friction in its two tangent directions: "
                                     "cone: the force within the disc |f| <= mu N (Bullet's default); pyramid: each "
                                     "direction within mu N; auto: cone for a differential drive (every result of "
                                     "this project was measured with it), pyramid for a skid steer, which with the "
                                     "cone turns 2.2 times slower than Coulomb friction says and with the pyramid "
                                     "14 % faster (docs/physics.md, \"Skid steer\")")
                       .one_of({"auto", "cone", "pyramid"}),
               },
               "", "", {}, {}, {}, {}});

  SectionSpec ground_section{
      "ground",
      "The floor: a plane through the world origin, level or tilted, and static boxes resting on it (a bump, a "
      "step, a wall), with the ground's friction and no restitution (docs/physics.md, section Ground). Gravity "
      "stays along -z; the pose the controller observes is the planar (x, y, yaw) projection of the axle "
      "midpoint's frame. Bullet plant only.",
      {
          ParamSpec::number("slope_rad", 0.0, "rad",
                            "angle of the plane to the horizontal; the robot starts on it, tilted with it. "
                            "0.35 rad (20 degrees) needs mu > tan(0.35) = 0.37 to hold the robot and costs "
                            "the stock robot 0.30 N m per wheel of the 2 N m limit to hold or climb")
              .at_least(-0.35)
              .at_most(0.35),
          ParamSpec::number("uphill_heading_rad", 0.0, "rad",
                            "direction of steepest ascent in the world xy plane, counter-clockwise from world "
                            "x: the surface is z = tan(slope_rad) (x cos(this) + y sin(this))"),
      },
      "", "", {}, {}, {}, {}};
  ground_section.lists.push_back(
      {"boxes",
       "static boxes on the floor, each a mapping of the keys below; a box may not overlap the robot's footprint "
       "at initial_pose",
       {
           ParamSpec::number_list("size_m", std::nullopt, "m",
                                  "full extents (x, y, z) along the box's own axes; z is its height above "
                                  "the ground surface")
               .with_length(3)
               .greater_than(0)
               .at_most(100),
           ParamSpec::number_list("position_m", std::nullopt, "m",
                                  "world (x, y) of the centre of its bottom face; it rests on the surface there "
                                  "(tilted with a slope)")
               .with_length(2)
               .world_coordinate(),
           ParamSpec::number("yaw_rad", 0.0, "rad", "heading of the box's x axis seen from above, from world x"),
           ParamSpec::number("friction", std::nullopt, "",
                             "Coulomb friction of the box (Bullet multiplies it by the wheel's); when not "
                             "given, physics.ground_friction")
               .at_least(0)
               .optional_key(),
       },
       500});
  s.push_back(ground_section);

  s.push_back({"plant",
               "The robot as it really is, when it differs from what the controller believes: every key here "
               "changes the simulated robot only; the controller and the inner loops keep the URDF's geometry "
               "and the motor: model (docs/physics.md, section The plant).",
               {
                   ParamSpec::string("model", std::string("bullet"),
                                     "bullet: the URDF in the Bullet world (contacts, slip, pushes); kinematic: "
                                     "the motor models drive exact unicycle kinematics, no forces (about 100x "
                                     "faster, for screening; no pushes, no payload, no torque columns)")
                       .one_of({"bullet", "kinematic"}),
                   ParamSpec::number("wheel_radius_scale_left", 1.0, "",
                                     "real left wheel radius / the URDF's: Bullet gets a wheel sphere (or "
                                     "cylinder) of that radius and the wheel joint raised by the difference, so "
                                     "the chassis stays level")
                       .greater_than(0.5)
                       .less_than(2.0),
                   ParamSpec::number("wheel_radius_scale_right", 1.0, "", "the same for the right wheel")
                       .greater_than(0.5)
                       .less_than(2.0),
                   ParamSpec::number("track_scale", 1.0, "",
                                     "real wheel separation / the URDF's: both wheel joints moved along y "
                                     "about their midpoint")
                       .greater_than(0.5)
                       .less_than(2.0),
                   ParamSpec::number("payload_mass_kg", 0.0, "kg",
                                     "a point mass fixed to the chassis, added to the base link's mass, centre "
                                     "of mass and inertia (parallel-axis theorem); Bullet plant only")
                       .at_least(0)
                       .at_most(100),
                   ParamSpec::number_list("payload_position_m", NumberList{0.0, 0.0, 0.0}, "m",
                                          "where the payload sits, (x, y, z) in the base link frame (the axle "
                                          "midpoint for diffbot); each within 2 m: a payload rides on the robot, and far "
                                          "off its m r^2 dwarfs the chassis' inertia (1e300 m made it infinite)")
                       .with_length(3)
                       .at_least(-2)
                       .at_most(2),
                   ParamSpec::number("motor_gain_scale_left", 1.0, "",
                                     "DC gain of the left motor / the identified model's (H and D scaled)")
                       .greater_than(0)
                       .at_most(10),
                   ParamSpec::number("motor_gain_scale_right", 1.0, "", "the same for the right motor")
                       .greater_than(0)
                       .at_most(10),
                   ParamSpec::number("motor_bandwidth_scale_left", 1.0, "",
                                     "natural frequency of the left motor / the identified model's, at the "
                                     "same damping and DC gain (logm of G, scaled, re-discretised with a "
                                     "zero-order hold); a model without a real logarithm is refused")
                       .greater_than(0)
                       .at_most(10),
                   ParamSpec::number("motor_bandwidth_scale_right", 1.0, "", "the same for the right motor")
                       .greater_than(0)
                       .at_most(10),
                   ParamSpec::integer("latency_ticks", 0,
                                      "whole control periods between the inner loops' motor inputs and the "
                                      "motors (a FIFO, zeros at the start): a delay the controller does not model")
                       .at_least(0)
                       .at_most(1000),
                   ParamSpec::integer("encoder_counts_per_rev", 0,
                                      "0: wheel speeds measured exactly; N: each wheel's angle is counted in "
                                      "whole counts of 2 pi / N and the speed is the count difference over the "
                                      "last period (multiples of 2 pi / N / control.period_s)")
                       .at_least(0)
                       .at_most(100000000),
                   ParamSpec::boolean("odometry", false,
                                      "false: the controller sees the true pose (plus noise:); true: the pose "
                                      "dead-reckoned from the (counted) wheel angles with the URDF's nominal "
                                      "geometry, from initial_pose, as the paper's encoder-only robot does"),
               },
               "", "", {}, {}, {}, {}});

  s.push_back({"control", "The lockstep loop.",
               {
                   ParamSpec::number("period_s", 0.01, "s",
                                     "control period (the paper's myRIO runs at 10 ms); a run takes duration_s / "
                                     "period_s ticks, at least 1 and at most 1e9 (kMaxControlTicks, "
                                     "sim/control_period.h: days of CPU, hundreds of GB of log)")
                       .greater_than(0)
                       .at_most(1),
                   ParamSpec::number("max_wheel_speed_radps", std::nullopt, "rad/s",
                                     "desired wheel speeds are clamped to +-this before the inner loop; when "
                                     "not given, the smaller <limit velocity> of the URDF's wheel joints, or "
                                     "30 rad/s when they give none (scenario.resolved.yaml says which)")
                       .greater_than(0)
                       .optional_key(),
               },
               "", "", {}, {}, {}, {}});
  // Declared with their loaders, sim/control_section.cpp.
  s.back().keys.push_back(step_timeout_key());
  for (ParamSpec& k : compute_delay_keys()) s.back().keys.push_back(std::move(k));

  s.push_back({"initial_pose", "Pose of the axle midpoint at t = 0; the robot starts at rest on the ground.",
               {
                   ParamSpec::number("x", 0.0, "m", "world x").world_coordinate(),
                   ParamSpec::number("y", 0.0, "m", "world y").world_coordinate(),
                   ParamSpec::number("theta", 0.0, "rad", "heading, counter-clockwise from world x"),
               },
               "", "", {}, {}, {}, {}});

  s.push_back(selected_section("reference", "The reference trajectory; `type` picks the kind and its keys.", "type",
                                "circle", trajectory_registry(), find_trajectory));
  s.push_back(selected_section("controller", "The tracking controller; `name` picks it and its keys.", "name",
                                "open_loop", controller_registry(), find_controller));
  s.push_back(selected_section("inner_loop",
                                "The per-wheel speed loop between inverse kinematics and the motor model.", "name",
                                "none", wheel_loop_registry(), find_wheel_loop));

  s.push_back({"noise", "Gaussian noise on what the controller measures (the log keeps the true pose), drawn from "
                        "one generator seeded with `seed`.",
               {
                   ParamSpec::number("pose_xy_std_m", 0.0, "m", "standard deviation on x and y of the measured pose")
                       .at_least(0),
                   ParamSpec::number("pose_theta_std_rad", 0.0, "rad", "standard deviation on the measured heading")
                       .at_least(0),
                   ParamSpec::number("wheel_speed_std_radps", 0.0, "rad/s",
                                     "standard deviation on each measured wheel speed")
                       .at_least(0),
               },
               "", "", {}, {}, {}, {}});

  s.push_back({"disturbance", "A push on the chassis, to see how a controller recovers.",
               {
                   ParamSpec::number("push_start_s", 0.0, "s", "when the push starts").at_least(0),
                   ParamSpec::number("push_duration_s", 0.0, "s", "how long it lasts; 0: no push").at_least(0),
                   ParamSpec::number_list("push_force_N", NumberList{0.0, 0.0}, "N",
                                          "horizontal force (x, y) in the world frame, at the chassis' centre of mass; "
                                          "each at most 1000 N either way: 1 g on the heaviest robot a scenario "
                                          "makes (a payload of at most 100 kg)")
                       .with_length(2)
                       .at_least(-1000)
                       .at_most(1000),
               },
               "", "", {}, {}, {}, {}});

  SectionSpec metrics_section{
      "metrics",
      "Where the tracking figures are measured, and what settling_time_s, recovery_time_s and route_complete "
      "wait for (docs/outputs.md). The headline tracking metrics (max_error_norm_m, rms_error_m, "
      "max_heading_error_rad, max_cross_track_m, ...) are over the tracking window, which leaves out the "
      "approach from the start pose; their run_* twins are over the whole run.",
      {
          ParamSpec::number("window_start_s", std::nullopt, "s",
                            "the tracking window holds the ticks at t >= this; when not given, a quarter of "
                            "duration_s (the approach left out); 0: the whole run. Must be less than duration_s")
              .at_least(0)
              .optional_key(),
          ParamSpec::number("window_end_s", 0.0, "s",
                            "the tracking window holds the ticks at t <= this; 0 or less: to the end of the run; "
                            "else greater than window_start_s"),
          ParamSpec::number("settle_threshold_m", 0.05, "m",
                            "the band of the error norm (e_norm <= this) that settling_time_s and "
                            "recovery_time_s wait for")
              .greater_than(0),
          ParamSpec::number("settle_hold_s", 1.0, "s",
                            "the robot has settled only if it stays in the band to the end of the run and "
                            "for at least this long; a run that enters the band for good less than this "
                            "before its end has not settled (null)")
              .at_least(0),
          ParamSpec::number("goal_tolerance_m", 0.05, "m",
                            "a route is complete when the robot comes within this of its end point, stays "
                            "there to the end of the run and stands still (docs/outputs.md)")
              .greater_than(0),
      },
      "", "", {}, {}, {}, {}};
  s.push_back(metrics_section);

  s.push_back({"output", "What a run writes.",
               {
                   ParamSpec::boolean("trajectory", true, "write trajectory.csv (metrics.json is always written)"),
               },
               "", "", {}, {}, {}, {}});

  SectionSpec render_section{"render", "PNG frames and trajectory.png from the off-screen renderer (docs/rendering.md).",
                             render::render_param_specs(), "", "", {}, {}, {}, {}};
  render_section.check = render::check_render_params;
  s.push_back(render_section);

  SectionSpec hil_section{"hil", "Hardware in the loop: the UDP bridge to the board (docs/hil-protocol.md).",
                          hil::hil_param_specs(), "", "", {}, {}, {}, {}};
  hil_section.check = hil::hil_param_check();
  s.push_back(hil_section);
  return s;
}

std::string markdown_row(const std::string& key, const ParamSpec& p) {
  std::string def = p.default_value ? "`" + format_value(*p.default_value) + "`" : (p.optional ? "(unset)" : "required");
  std::string rule = p.rule_text();
  return "| `" + key + "` | " + to_string(p.type) + " | " + (p.unit.empty() ? "" : p.unit) + " | " + def + " | " +
         rule + " | " + p.doc + " |\n";
}

}  // namespace

const std::vector<SectionSpec>& scenario_schema() {
  static const std::vector<SectionSpec> schema = build_schema();
  return schema;
}

std::string scenario_keys_markdown() {
  std::ostringstream md;
  md << "# Scenario keys\n\n"
     << "Generated by `trackbench keys` from the schema the loader uses (sim/scenario_schema.cpp); "
        "do not edit by hand. Every key is checked at load: an unknown key, a wrong type, a value "
        "out of range or a missing file stops the run before any output is written, with one line "
        "`FILE:LINE: key.path: message` and exit code 2. Any key can be overridden from the command "
        "line with `--set key.path=value` (the value is read as YAML, so `--set reference.center=[1,2]` "
        "works). Numbers must be finite. In a file with a `compare:` list, `--set key=value` reaches "
        "every run after its entry's sections (each run must accept the key) and `--set NAME.key=value` "
        "only the run named NAME.\n\n"
     << "`plugins` (top level): a list of files that add controllers and inner loops, C++ plugin "
        "libraries (`.so`, plugins/plugin.h) and Python files (`.py`); paths are relative to the "
        "scenario's folder (given with `--set`, to the working folder). Their entries are named like "
        "the built-ins below, and their keys are validated and documented the same way: "
        "`trackbench keys --plugin FILE`. See docs/writing-a-controller.md.\n\n";
  for (const auto& section : scenario_schema()) {
    const std::string prefix = section.name.empty() ? "" : section.name + ".";
    md << "## " << (section.name.empty() ? "top level" : "`" + section.name + "`") << "\n\n" << section.doc << "\n\n";
    if (section.selector.empty()) {
      md << "| key | type | unit | default | rule | meaning |\n|---|---|---|---|---|---|\n";
      for (const auto& k : section.keys) md << markdown_row(prefix + k.key, k);
      for (const auto& list : section.lists) {
        md << "| `" << prefix << list.key << "` | list | | `[]` | at most " << list.max_items
           << " | " << list.doc << " |\n";
        for (const auto& k : list.item_keys) md << markdown_row(prefix + list.key + "[]." + k.key, k);
      }
      md << "\n";
      continue;
    }
    md << "`" << prefix << section.selector << "` (default `" << section.default_choice << "`) is one of:\n\n";
    for (const auto& choice : section.choices) {
      md << "### " << prefix << section.selector << ": " << choice << "\n\n";
      const auto* keys = section.keys_for(choice);
      if (!keys || keys->empty()) {
        md << "No further keys.\n\n";
        continue;
      }
      md << "| key | type | unit | default | rule | meaning |\n|---|---|---|---|---|---|\n";
      for (const auto& k : *keys) md << markdown_row(prefix + k.key, k);
      md << "\n";
    }
  }
  // Entries added by the plugins loaded in this process (`trackbench keys --plugin FILE`).
  const auto added_section = [&md](const std::string& prefix, const char* title, const std::vector<std::string>& names,
                                   const auto& find) {
    bool any = false;
    for (const auto& name : names) {
      const auto* e = find(name);
      if (!e || e->origin.empty()) continue;
      if (!any) md << "## " << title << " from plugins\n\n";
      any = true;
      md << "### " << prefix << "name: " << name << "\n\nFrom `" << e->origin << "`. " << e->summary << "\n\n";
      if (e->params.empty()) {
        md << "No further keys.\n\n";
        continue;
      }
      md << "| key | type | unit | default | rule | meaning |\n|---|---|---|---|---|---|\n";
      for (const auto& k : e->params) md << markdown_row(prefix + k.key, k);
      md << "\n";
    }
  };
  added_section("controller.", "Controllers", controller_names(), find_controller);
  added_section("inner_loop.", "Inner loops", wheel_loop_names(), find_wheel_loop);
  return md.str();
}

}  // namespace trackbench
