# The dense QP solver (issue 22 item 2): Eigen only, no other dependency (docs/solver.md). Ipopt,
# the reference it is tested against, is a test-only dependency (tests/solvers).
trackbench_library(trackbench_solvers solvers
  dense_qp.cpp
)
target_link_libraries(trackbench_solvers PUBLIC Eigen3::Eigen)
