# Controller tests: no physics world. kinematic_sim.* is the closed loop the tracking tests share.
trackbench_add_test(controllers_tests
  SOURCES
    excitation_test.cpp
    graceful_test.cpp
    kinematic_sim.cpp
    lqr_design_test.cpp
    lqr_report_test.cpp
    mppi_test.cpp
    open_loop_test.cpp
    polar_test.cpp
    regulated_pure_pursuit_test.cpp
    riccati_test.cpp
    tracking_test.cpp
    trajectories_test.cpp
    wheel_loops_test.cpp
  LIBS trackbench_controllers)
