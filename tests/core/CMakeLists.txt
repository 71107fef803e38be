trackbench_add_test(core_tests
  SOURCES kinematics_test.cpp motor_model_test.cpp motor_forms_test.cpp params_test.cpp trajectory_test.cpp path_projection_test.cpp route_test.cpp
  LIBS trackbench_core)
