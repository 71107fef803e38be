trackbench_add_test(controllers_tests
  SOURCES open_loop_test.cpp
  LIBS trackbench_controllers)
