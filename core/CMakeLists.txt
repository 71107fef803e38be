add_library(trackbench_core STATIC
  kinematics.cpp
  motor_model.cpp
  params.cpp
  trajectory.cpp
)
add_library(trackbench::core ALIAS trackbench_core)
set_target_properties(trackbench_core PROPERTIES EXPORT_NAME core POSITION_INDEPENDENT_CODE ON)
target_include_directories(trackbench_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/trackbench>)
target_link_libraries(trackbench_core PUBLIC Eigen3::Eigen)
trackbench_warnings(trackbench_core)
install(TARGETS trackbench_core EXPORT trackbenchTargets)
