# Experiments: grids and Monte Carlo trials of a scenario, run in parallel, sharded and merged.
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
trackbench_library(trackbench_experiments experiments experiment.cpp runner.cpp cell_file.cpp folder_lock.cpp)
target_link_libraries(trackbench_experiments PUBLIC trackbench_sim PRIVATE yaml-cpp Threads::Threads ZLIB::ZLIB)
