# Experiments: grids and Monte Carlo trials of a scenario, run in parallel, sharded and merged.
find_package(Threads REQUIRED)
trackbench_library(trackbench_experiments experiments experiment.cpp runner.cpp)
target_link_libraries(trackbench_experiments PUBLIC trackbench_sim PRIVATE yaml-cpp Threads::Threads)
