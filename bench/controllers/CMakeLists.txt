# `build/bench/controllers/nav2_bench`: step time (p50/p99/max, microseconds) of regulated_pure_pursuit,
# graceful and mppi (K = 1000, T = 30) in a closed kinematic loop (printed, not asserted; docs/controllers.md).
add_executable(nav2_bench nav2_bench.cpp)
target_link_libraries(nav2_bench PRIVATE trackbench_controllers)
trackbench_warnings(nav2_bench)
