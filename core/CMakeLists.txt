trackbench_library(trackbench_core core
  input_file.cpp
  kinematics.cpp
  motor_model.cpp
  params.cpp
  route.cpp
  trajectory.cpp
)
target_link_libraries(trackbench_core PUBLIC Eigen3::Eigen)
