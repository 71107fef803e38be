add_library(trackbench_controllers STATIC
  frame_error.cpp
  kanayama.cpp
  lqr_design.cpp
  lqr_report.cpp
  lqr_tracking.cpp
  open_loop.cpp
  polar.cpp
  pure_pursuit.cpp
  registry.cpp
  riccati.cpp
  wheel_loops.cpp
)
add_library(trackbench::controllers ALIAS trackbench_controllers)
set_target_properties(trackbench_controllers PROPERTIES EXPORT_NAME controllers POSITION_INDEPENDENT_CODE ON)
target_link_libraries(trackbench_controllers PUBLIC trackbench_core)
trackbench_warnings(trackbench_controllers)
install(TARGETS trackbench_controllers EXPORT trackbenchTargets)
