# What every test and fuzz binary shares: where the source and build trees are (test_paths.h).
add_library(trackbench_test_paths STATIC test_paths.cpp)
target_include_directories(trackbench_test_paths PUBLIC ${PROJECT_SOURCE_DIR})
trackbench_warnings(trackbench_test_paths)
