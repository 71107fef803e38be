// A scenario: everything one run needs, validated as a whole at load, before any output exists.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/motor_model.h"
#include "core/noise.h"
#include "core/params.h"
#include "core/types.h"
#include "sim/robot_model.h"
#include "sim/world.h"

namespace trackbench {

struct ControllerSetup;  // controllers/controller.h

// A key of a fixed section whose value is a list of mappings, each validated against item_keys
// (`ground.boxes: [{size_m: [...], position_m: [...]}, ...]`); an empty list when left out.
struct ListSpec {
  std::string key;
  std::string doc;
  std::vector<ParamSpec> item_keys;
  std::size_t max_items = 0;
};

// One section of a scenario file. A fixed section has a fixed list of keys; a selected section
// (reference, controller, inner_loop) has a selector key whose value picks its other keys from a
// registry.
struct SectionSpec {
  std::string name;  // "" for the top level
  std::string doc;
  std::vector<ParamSpec> keys;
  std::string selector;  // "type" or "name" for a selected section, else empty
  std::string default_choice;
  std::vector<std::string> choices;
  std::function<const std::vector<ParamSpec>*(const std::string&)> keys_for;
  std::function<ParamSetCheck(const std::string&)> check_for;
  ParamSetCheck check;  // cross-key rules of a fixed section; may be empty
  std::vector<ListSpec> lists = {};  // keys of a fixed section that hold lists of mappings
};

// The whole schema, in the order of the documentation and of scenario.resolved.yaml.
const std::vector<SectionSpec>& scenario_schema();

// docs/scenario-keys.md, generated from the schema (tests check the committed copy is current).
std::string scenario_keys_markdown();

struct SelectedSection {
  std::string choice;  // the selector's value, e.g. "polar"
  ParamSet params;
};

struct Scenario {
  std::string source_path;  // the YAML file it came from
  std::string name;
  std::string description;
  std::uint64_t seed = 1;
  double duration_s = 0.0;
  // Things the loader found suspicious but runnable, one line each ("FILE:LINE: key: message");
  // the commands print them and scenario.resolved.yaml keeps them.
  std::vector<std::string> warnings;
  // What the loader took from the robot description that a user should know of (links lumped,
  // casters found or none), one line each; the commands print them, scenario.resolved.yaml says
  // the same in its comments.
  std::vector<std::string> notes;
  std::vector<std::string> plugins;  // absolute paths of the plugin files it loaded (`plugins:`)

  std::string urdf_path;  // absolute
  RobotModel robot;
  WheelJoints wheels;
  // A skid steer's track as it turns (robot.effective_track_m, else the distance between its
  // sides); 0 for a differential drive, whose track is its geometry's.
  double effective_track_m = 0.0;
  std::string motor_model_path;  // absolute
  MotorModelParams motor;
  PhysicsSettings physics;
  int substeps = 10;
  double period_s = 0.01;
  double max_wheel_speed_radps = 30.0;
  double step_timeout_s = 10.0;  // control.step_timeout_s: a plugin's or Python step's deadline [s]
  Pose2 initial_pose;

  SelectedSection reference;
  SelectedSection controller;
  SelectedSection inner_loop;

  // The robot as it really is (`plant:`), which may differ from what the controller believes:
  // the controller and the inner loops keep `wheels.geometry` and `motor` (the nominal model).
  struct PlantSettings {
    enum class Model { kBullet, kKinematic };
    Model model = Model::kBullet;
    double wheel_radius_scale_left = 1.0, wheel_radius_scale_right = 1.0;
    double track_scale = 1.0;
    double payload_mass_kg = 0.0;
    Eigen::Vector3d payload_position_m = Eigen::Vector3d::Zero();  // in the base (root) frame
    double motor_gain_scale_left = 1.0, motor_gain_scale_right = 1.0;
    double motor_bandwidth_scale_left = 1.0, motor_bandwidth_scale_right = 1.0;
    int latency_ticks = 0;           // whole control ticks between the inner loops and the motors
    int encoder_counts_per_rev = 0;  // 0: wheel speeds are measured exactly
    bool odometry = false;           // the controller sees the dead-reckoned pose

    // Derived at load. The URDF with the scaled wheels, the moved wheel joints and the payload
    // in the base link (the Bullet plant builds its world from these), the real geometry (the
    // kinematic plant) and each wheel's real motor model.
    RobotModel robot;
    WheelJoints wheels;
    double left_wheel_radius_m = 0.0, right_wheel_radius_m = 0.0, half_track_m = 0.0;
    MotorModelParams left_motor, right_motor;

    // Anything between the plant and the controller (latency, encoders, odometry).
    bool has_sensor_or_actuator_effects() const {
      return latency_ticks > 0 || encoder_counts_per_rev > 0 || odometry;
    }
  } plant;

  SensorNoise noise;
  // A push on the chassis: force_N (world x, y) from push_start_s for push_duration_s.
  struct Push {
    double start_s = 0.0, duration_s = 0.0;
    double fx_N = 0.0, fy_N = 0.0;
  } push;
  // Where the tracking figures are measured, and the settling and goal bands (`metrics:`,
  // docs/outputs.md).
  struct MetricSettings {
    double window_start_s = 0.0;  // a loaded scenario's is never left to a default: see metrics_section.cpp
    double window_end_s = 0.0;  // 0 or less: the end of the run
    double settle_threshold_m = 0.05;
    double settle_hold_s = 1.0;
    double goal_tolerance_m = 0.05;
  } metrics;

  // When the controller's command takes effect (control.compute_delay, docs/physics.md):
  // at the tick (none), fixed_s into the period or a later tick (fixed), or after the step's own
  // wall-clock time (measured).
  struct ComputeDelay {
    enum class Mode { kNone, kFixed, kMeasured };
    Mode mode = Mode::kNone;
    double fixed_s = 0.0;  // [s], kFixed
  } compute_delay;

  bool write_trajectory = true;
  ParamSet render;  // validated against render::render_param_specs()
  ParamSet hil;     // validated against hil::hil_param_specs()

  std::int64_t ticks() const;  // duration / period
  // Every key with its value, defaults filled in, paths absolute: repeats the run exactly.
  std::string resolved_yaml;
};

// The plant's robot, wheels and motors (scenario.plant), or the nominal ones for a Scenario that
// was filled in by hand rather than loaded (its plant part then empty).
const RobotModel& plant_robot(const Scenario& scenario);
const WheelJoints& plant_wheels(const Scenario& scenario);
const MotorModelParams& plant_left_motor(const Scenario& scenario);
const MotorModelParams& plant_right_motor(const Scenario& scenario);

// One "--set key.path=value" override; value is parsed as YAML (so lists work: "[1, 2]").
struct Override {
  Override(std::string path_, std::string value_, std::string label_ = "")
      : path(std::move(path_)), value(std::move(value_)), label(std::move(label_)) {}
  std::string path;
  std::string value;
  // Where it comes from, for messages: empty for "--set path=value"; an experiment's grid or
  // draw says "FILE:LINE: experiment.draws.KEY = VALUE".
  std::string label;
};
// Parses "key.path=value"; throws ConfigError for a malformed one.
Override parse_override(const std::string& text);

// Limits on a scenario or motor model file (docs/outputs.md, Limits): far above any real one (the
// shipped files are under 4 kB and 300 nodes), far below what makes the YAML parser take minutes
// and gigabytes. yaml-cpp builds a mapping in time quadratic in its keys: 49,000 keys took 6 s
// of CPU, 500,000 (a 5 MB file) minutes at 600 MB; 5,000 take 0.07 s.
inline constexpr std::uintmax_t kMaxYamlFileBytes = 1024 * 1024;
inline constexpr std::size_t kMaxYamlNodes = 10000;

// The share of a run that the tracking window leaves out when `metrics.window_start_s` is not
// given: the approach from the start pose (sim/metrics_section.cpp says why a quarter).
inline constexpr double kDefaultApproachFraction = 0.25;

// The text of a scenario or motor model file, within both limits: throws ConfigError "FILE: ..."
// for a missing, unreadable or too large file, "FILE:LINE: more than ... YAML nodes" for too many
// nodes (counted before any node is built) or "FILE:LINE: malformed YAML: ...".
std::string read_yaml_text(const std::string& path);

// Loads and validates a scenario. Every error is a ConfigError with one line
// "FILE:LINE: key.path: what is wrong" (or "--set key=value: key.path: ..." for an override).
// A file with a compare: list describes several runs: `entry` names the one to load (a file
// with such a list and no entry is refused rather than run as its base alone).
Scenario load_scenario(const std::string& path, const std::vector<Override>& overrides = {},
                       const std::string& entry = "");

// A comparison: the runs of one scenario file's `compare:` list (each the base scenario with the
// entry's sections replacing the base's; the entry's name names the run), or the file's one run
// when it has no such list; and the paper's values to print beside ours (`paper_reference:`).
//
// Overrides are applied to each run after its entry's sections, so a run runs with the value
// given. `--set key=value` reaches every run (and each must accept it: a key one run's controller
// lacks is an error, not skipped); `--set NAME.key=value` reaches the run named NAME only.
struct ComparePlan {
  std::string name, description;  // the file's top-level name: and description: (titles of plots)
  std::vector<Scenario> runs;
  // Per run, the indices (into the overrides given) of the overrides that reached it.
  std::vector<std::vector<std::size_t>> applied_overrides;
  std::map<std::string, std::vector<std::pair<std::string, double>>> paper_reference;
  // Per run with paper figures whose setup the overrides changed: the keys that differ from the
  // file's own ("duration_s 20 (the paper's 200)"). Its paper figures are not to be shown.
  std::map<std::string, std::vector<std::string>> paper_setup_differences;
};
ComparePlan load_compare(const std::string& path, const std::vector<Override>& overrides = {});

// What the scenario's controller is told when it is created: the geometry, the period, the wheel
// speed clamp and the seed.
ControllerSetup controller_setup(const Scenario& scenario);

// Where the models, scenarios and scripts are: sim/install_paths.h (data_dir(), resolve_data_path()).

// Loads a motor model file of any form (`form:` discrete, the default and models/motor_paper.yaml's,
// continuous, second_order or dc_motor; core/motor_model.h). Errors are ConfigErrors
// "FILE:LINE: key: message".
MotorModelDescription load_motor_description(const std::string& path);
// The file's model as a discrete one: at period_s (converted when the file's sample time differs,
// a ConfigError with the reason when it cannot be), or, with period_s <= 0, a discrete file at its
// own Ts_s and any other form at 10 ms.
MotorModelParams load_motor_model(const std::string& path, double period_s = 0.0);

}  // namespace trackbench
