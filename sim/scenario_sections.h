// The scenario sections that load themselves (docs: ../shared design note "scenario sections"):
// each takes its validated keys and what it needs of the others, passed in, and fills its part of
// the Scenario. Private to sim/; errors are ConfigErrors naming the file, line and key.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/params.h"
#include "sim/scenario.h"
#include "sim/scenario_source.h"

namespace trackbench {

// `control:`: period_s (checked against duration_s, which sc holds) and step_timeout_s, the
// deadline of a plugin's or Python controller's step (plugins/guard.h). `root` is the run's
// top-level node, for the line of a message. control.max_wheel_speed_radps comes with the URDF.
void load_control_section(const ParamSet& control, const YAML::Node& root, const Source& src, Scenario& sc);
// The declaration of control.step_timeout_s (the schema's control section lists it).
ParamSpec step_timeout_key();
// The declarations of control.compute_delay and control.compute_delay_s.
std::vector<ParamSpec> compute_delay_keys();

// `metrics:`. A window_start_s not given is the rule's (a quarter of duration_s; metrics.json
// says which it was). `node` is the section's node (undefined when the file has none), for the
// line of a message.
Scenario::MetricSettings load_metrics_section(const ParamSet& keys, double duration_s, const YAML::Node& node,
                                              const Source& src);

// `paper_reference: {RUN: {METRIC: value}}` of a compare file: each RUN a compare entry's name.
std::map<std::string, std::vector<std::pair<std::string, double>>> load_paper_reference(
    const YAML::Node& node, const std::vector<std::string>& run_names, const Source& src);

// The keys in which one run's scenario.resolved.yaml differs from the paper's setup (the same run
// of the same file, loaded without overrides), as "key VALUE (the paper's VALUE)"; keys that
// change no result (name, description, output.*, render.*) are left out.
std::vector<std::string> setup_differences(const std::string& resolved, const std::string& paper_resolved);

// `reference.file` of a route: the CSV read into `points` (the key dropped), so that
// scenario.resolved.yaml holds the waypoints themselves. `node` is the reference section's node.
void read_route_file(const Source& src, const YAML::Node& node, ParamSet& set);

// `robot:`: loads the URDF (sc.robot, sc.urdf_path), finds or checks the wheels and casters
// (sc.wheels, sc.physics.casters) and the nominal geometry the controllers get, filling in the keys
// found in `robot` and saying where each came from in `resolved_notes` (scenario.resolved.yaml) and
// sc.notes (stderr). `root` is the run's top-level node, for the line of a message.
void load_robot_section(ParamSet& robot, const YAML::Node& root, const Source& src, Scenario& sc,
                        std::map<std::string, std::string>& resolved_notes);

// physics.friction_model: `auto` resolved for the robot's wheels (cone for a differential drive,
// pyramid for a skid steer), written back into `physics` with a note saying why.
PhysicsSettings::Friction resolve_friction_model(ParamSet& physics, const WheelJoints& wheels,
                                                 std::map<std::string, std::string>& resolved_notes);

// control.compute_delay and control.compute_delay_s (`control` is the section's node): a fixed
// delay needs its compute_delay_s and nothing else takes one; a delay needs a simulated plant
// (hil.mode off: on hardware the delay is real) and motor models with a continuous equivalent
// (the command switches part-way through a period).
Scenario::ComputeDelay load_compute_delay(const ParamSet& control, const YAML::Node& control_node, const Scenario& sc,
                                          const Source& src);

}  // namespace trackbench
