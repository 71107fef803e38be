add_library(trackbench_controllers STATIC
  open_loop.cpp
  registry.cpp
  wheel_loops.cpp
)
add_library(trackbench::controllers ALIAS trackbench_controllers)
set_target_properties(trackbench_controllers PROPERTIES EXPORT_NAME controllers POSITION_INDEPENDENT_CODE ON)
target_link_libraries(trackbench_controllers PUBLIC trackbench_core)
trackbench_warnings(trackbench_controllers)
install(TARGETS trackbench_controllers EXPORT trackbenchTargets)
