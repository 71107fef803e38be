# `build/bench/solvers/qp_bench`: the dense QP solver on the condensed MPC QP, horizon 10, 20, 40,
# cold and warm (printed, not asserted; docs/solver.md).
add_executable(qp_bench qp_bench.cpp)
target_link_libraries(qp_bench PRIVATE trackbench_solvers benchmark::benchmark)
trackbench_warnings(qp_bench)
