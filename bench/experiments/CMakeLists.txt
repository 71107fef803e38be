# `cmake --build build --target bench-experiments`: trials/s on 1 and 2 workers, the kinematic
# plant's speedup, and peak memory for 100 and 1,000 trials (printed, not asserted).
add_custom_target(bench-experiments
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/experiment_bench.py $<TARGET_FILE:trackbench>
  DEPENDS trackbench USES_TERMINAL)
