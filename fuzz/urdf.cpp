// The URDF loader (sim/robot_model.h): the input is a URDF file. What load_urdf accepts goes on
// the way a scenario takes it: the wheel joints of the default scenario (find_wheels), a plant
// that differs from the model (changed_robot), and a Bullet world built from it and stepped a
// few times (sim/world.cpp is the project's own URDF-to-Bullet builder).
#include <cstdint>
#include <string>

#include "fuzz/fuzz_support.h"
#include "sim/robot_model.h"
#include "sim/world.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace trackbench;
  const std::string& path = fuzz::scratch_file("robot.urdf");
  fuzz::write_file(path, data, size);
  try {
    const RobotModel model = load_urdf(path);
    const WheelJoints wheels = find_wheels(model, "left_wheel_joint", "right_wheel_joint");
    PlantGeometryChange change;
    change.left_radius_scale = 1.02;
    change.track_scale = 0.98;
    change.payload_kg = 0.5;
    change.payload_at = Eigen::Vector3d(-0.1, 0.0, 0.05);
    (void)changed_robot(model, wheels, change);
    World world(model, wheels, PhysicsSettings{}, Pose2{});
    world.set_wheel_targets(WheelSpeeds{5.0, 4.0});
    for (int i = 0; i < 5; ++i) world.step();
    (void)world.pose();
  } catch (const ConfigError& e) {
    fuzz::check_message(e);
  }
  return 0;
}
