# The dense QP solver (issue 22 item 2): random problems to a KKT check, the statuses, warm starts;
# and, when Ipopt is installed (coinor-libipopt-dev, scripts/setup), the comparison with Ipopt.
trackbench_add_test(solvers_tests
  SOURCES qp_kkt_random_test.cpp qp_status_test.cpp qp_warm_start_test.cpp
  LIBS trackbench_solvers)

# Ipopt is a test-only reference: never linked into a library or the program.
pkg_check_modules(IPOPT IMPORTED_TARGET ipopt)
if(IPOPT_FOUND)
  trackbench_add_test(solvers_ipopt_tests
    SOURCES qp_ipopt_test.cpp
    LIBS trackbench_solvers PkgConfig::IPOPT)
else()
  message(STATUS "Ipopt not found by pkg-config (coinor-libipopt-dev): the QP solver's Ipopt comparison "
                 "test (tests/solvers/qp_ipopt_test.cpp) is not built")
endif()
