trackbench_library(trackbench_controllers controllers
  excitation.cpp
  frame_error.cpp
  graceful.cpp
  horizon.cpp
  kanayama.cpp
  lqr_design.cpp
  lqr_report.cpp
  lqr_tracking.cpp
  mppi.cpp
  mpc_common.cpp
  mpc_ltv.cpp
  nmpc.cpp
  open_loop.cpp
  polar.cpp
  pure_pursuit.cpp
  regulated_pure_pursuit.cpp
  registry.cpp
  riccati.cpp
  wheel_loops.cpp
)
target_link_libraries(trackbench_controllers PUBLIC trackbench_core trackbench_solvers)
