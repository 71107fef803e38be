trackbench_library(trackbench_sim sim
  bullet_plant.cpp
  control_period.cpp
  kinematic_plant.cpp
  collada_guard.cpp
  mesh_file.cpp
  package_path.cpp
  plant_effects.cpp
  hil_link.cpp
  install_paths.cpp
  metrics.cpp
  robot_model.cpp
  sdf_model.cpp
  urdf_lumping.cpp
  run.cpp
  run_render.cpp
  scenario.cpp
  scenario_source.cpp
  robot_section.cpp
  metrics_section.cpp
  paper_reference.cpp
  scenario_schema.cpp
  waypoint_file.cpp
  route_file_section.cpp
  control_section.cpp
  output_path.cpp
  simulation.cpp
  world.cpp
  ground.cpp
)
target_link_libraries(trackbench_sim
  PUBLIC trackbench_controllers trackbench_plugins trackbench_render trackbench_hil
  PRIVATE PkgConfig::BULLET urdfdom::urdfdom_model yaml-cpp assimp::assimp EXPAT::EXPAT
          sdformat12::sdformat12 ${CMAKE_DL_LIBS})
# The data folder (models, scenarios, scripts) relative to the installed program's folder and to
# the Python module's (sim/install_paths.cpp). Relative only (cmake/InstallLayout.cmake). Both
# Python folders of the Debian rule (python3/, python3.X/) are as deep, so one path serves them.
trackbench_relative_path(data_from_program "${CMAKE_INSTALL_BINDIR}" "${TRACKBENCH_INSTALL_DATADIR}")
if(TRACKBENCH_PYTHON_SITE_DIR)
  set(python_site "${TRACKBENCH_PYTHON_SITE_DIR}")
else()
  set(python_site lib/python3/dist-packages)
endif()
trackbench_relative_path(data_from_module "${python_site}/trackbench" "${TRACKBENCH_INSTALL_DATADIR}")
set_source_files_properties(install_paths.cpp PROPERTIES COMPILE_DEFINITIONS
  "TRACKBENCH_DATA_FROM_PROGRAM=\"${data_from_program}\";TRACKBENCH_DATA_FROM_MODULE=\"${data_from_module}\"")
