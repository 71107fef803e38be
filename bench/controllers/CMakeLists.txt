# `build/bench/controllers/controller_bench`: the time of Controller::step() in a closed loop with a
# kinematic unicycle on a figure eight, p50 / p99 / max per controller of its table (printed, not
# asserted; docs/controllers.md has this machine's figures).
add_executable(controller_bench controller_bench.cpp)
target_link_libraries(controller_bench PRIVATE trackbench_controllers)
trackbench_warnings(controller_bench)
