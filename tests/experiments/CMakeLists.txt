trackbench_add_test(experiment_tests SOURCES experiment_cli_test.cpp cell_check_test.cpp grid_strings_test.cpp control_period_test.cpp LIBS trackbench_sim)
add_dependencies(experiment_tests trackbench)
target_include_directories(experiment_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim)
trackbench_test_built_files(experiment_tests TRACKBENCH_EXE trackbench)
# The statistics script against hand-checked numbers.
add_test(NAME experiments.stats_script
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_stats.py)
set_tests_properties(experiments.stats_script PROPERTIES ENVIRONMENT "TRACKBENCH_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
# A real single-node Slurm (as root; scripts/setup installs slurm-wlm and munge).
add_test(NAME experiments.slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:trackbench> ${PROJECT_SOURCE_DIR})
set_tests_properties(experiments.slurm PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE LABELS slurm)
# The verdicts through the command line (docs/experiments.md, "Verdicts").
trackbench_add_test(verdict_tests SOURCES verdict_cli_test.cpp LIBS trackbench_sim)
add_dependencies(verdict_tests trackbench)
target_include_directories(verdict_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim)
trackbench_test_built_files(verdict_tests TRACKBENCH_EXE trackbench)
# The experiment command's plumbing (issue 19, item 4): lock, signals, long names, --shard.
trackbench_add_test(experiment_plumbing_tests SOURCES experiment_plumbing_test.cpp LIBS trackbench_sim)
add_dependencies(experiment_plumbing_tests trackbench)
target_include_directories(experiment_plumbing_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim)
trackbench_test_built_files(experiment_plumbing_tests TRACKBENCH_EXE trackbench)
