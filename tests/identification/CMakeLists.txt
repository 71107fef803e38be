# Identification through the command line (issue 10): data simulated here from the paper's G, H,
# written as CSV, identified by `trackbench identify`; bad input refused with exit 2.
trackbench_add_test(identification_tests
  SOURCES identify_cli_test.cpp identify_math_test.cpp motor_forms_cli_test.cpp board_identify_test.cpp
          identify_doubts_cli_test.cpp
  LIBS trackbench_identification trackbench_sim)
target_include_directories(identification_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim)
add_dependencies(identification_tests trackbench trackbench-board-emu)
trackbench_test_built_files(identification_tests TRACKBENCH_EXE trackbench)
