add_executable(trackbench trackbench.cpp bench_command.cpp compare_command.cpp experiment_command.cpp identify_command.cpp
               plot_command.cpp)
target_include_directories(trackbench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(trackbench PRIVATE trackbench_sim trackbench_experiments trackbench_identification CLI11::CLI11)
# Python controllers (`plugins: [x.py]`): an embedded interpreter, started only when a scenario asks.
if(TARGET trackbench_python_embed)
  target_link_libraries(trackbench PRIVATE trackbench_python_embed)
  target_compile_definitions(trackbench PRIVATE TRACKBENCH_WITH_PYTHON=1)
endif()
trackbench_warnings(trackbench)
install(TARGETS trackbench EXPORT trackbenchTargets)
