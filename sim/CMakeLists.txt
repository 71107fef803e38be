trackbench_library(trackbench_sim sim
  bullet_plant.cpp
  control_period.cpp
  kinematic_plant.cpp
  mesh_file.cpp
  package_path.cpp
  plant_effects.cpp
  hil_link.cpp
  metrics.cpp
  robot_model.cpp
  run.cpp
  run_render.cpp
  scenario.cpp
  scenario_source.cpp
  metrics_section.cpp
  paper_reference.cpp
  scenario_schema.cpp
  waypoint_file.cpp
  route_file_section.cpp
  output_path.cpp
  simulation.cpp
  world.cpp
  ground.cpp
)
target_link_libraries(trackbench_sim
  PUBLIC trackbench_controllers trackbench_plugins trackbench_render trackbench_hil
  PRIVATE PkgConfig::BULLET urdfdom::urdfdom_model yaml-cpp assimp::assimp)
# Where relative model paths in a scenario are looked for after the scenario's own folder.
# The source tree while it exists, else the installed copy (share/trackbench).
target_compile_definitions(trackbench_sim PRIVATE TRACKBENCH_DATA_DIR="${PROJECT_SOURCE_DIR}"
                           TRACKBENCH_INSTALLED_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/trackbench")
