add_executable(trackbench trackbench.cpp)
target_link_libraries(trackbench PRIVATE trackbench_sim CLI11::CLI11)
trackbench_warnings(trackbench)
install(TARGETS trackbench EXPORT trackbenchTargets)
