# Controller tests: no physics world. kinematic_sim.* is the closed loop the tracking tests share.
trackbench_add_test(controllers_tests
  SOURCES
    excitation_test.cpp
    graceful_test.cpp
    kinematic_sim.cpp
    lqr_design_test.cpp
    lqr_report_test.cpp
    mppi_test.cpp
    mpc_ltv_test.cpp
    nmpc_test.cpp
    open_loop_test.cpp
    polar_test.cpp
    regulated_pure_pursuit_test.cpp
    riccati_test.cpp
    tracking_test.cpp
    trajectories_test.cpp
    wheel_loops_test.cpp
  LIBS trackbench_controllers)

# nmpc's converged SQP against Ipopt (coinor-libipopt-dev): Ipopt is a test-only reference, never
# linked into a library or the program (as tests/solvers).
pkg_check_modules(IPOPT_NMPC IMPORTED_TARGET ipopt)
if(IPOPT_NMPC_FOUND)
  trackbench_add_test(controllers_ipopt_tests
    SOURCES nmpc_ipopt_test.cpp
    LIBS trackbench_controllers PkgConfig::IPOPT_NMPC)
else()
  message(STATUS "Ipopt not found by pkg-config: tests/controllers/nmpc_ipopt_test.cpp is not built")
endif()
