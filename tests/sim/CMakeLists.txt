trackbench_add_test(sim_tests
  SOURCES
    bullet_precision_test.cpp
    urdf_loader_test.cpp
    physics_kinematics_test.cpp
    scenario_loader_test.cpp
    run_outputs_test.cpp
    paper_table1_test.cpp
    controllers_physics_test.cpp
    compare_test.cpp
    render_run_test.cpp
    noise_disturbance_test.cpp
    bad_input_test.cpp
    bad_input_limits_test.cpp
    path_metrics_test.cpp
    plant_test.cpp
    route_run_test.cpp
    urdf_limits_test.cpp
    urdf_detect_test.cpp
    ground_test.cpp
    urdf_mesh_test.cpp
    mesh_guard_test.cpp
    metric_table_test.cpp
    install_paths_test.cpp
    published_robots_test.cpp
    skid_steer_test.cpp
    sdf_model_test.cpp
    compute_delay_test.cpp
  LIBS trackbench_sim)
# The sim library keeps Bullet private; the precision test includes Bullet itself on purpose.
target_link_libraries(sim_tests PRIVATE PkgConfig::BULLET yaml-cpp)
add_dependencies(sim_tests trackbench)
trackbench_test_built_files(sim_tests TRACKBENCH_EXE trackbench)
# Every JSON file written on every shipped scenario parses with a strict parser (no NaN/Infinity).
add_test(NAME sim.strict_json
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/strict_json_test.py $<TARGET_FILE:trackbench>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/strict_json)
set_tests_properties(sim.strict_json PROPERTIES TIMEOUT 600)
# The stated limits that did not hold (issue 19, items 3 and 6): a small binary of its own.
trackbench_add_test(limits_hold_tests SOURCES limits_hold_test.cpp LIBS trackbench_sim)
add_dependencies(limits_hold_tests trackbench)
trackbench_test_built_files(limits_hold_tests TRACKBENCH_EXE trackbench)
# Nav2's three controllers through the CLI (tracking bounds, mppi's seed, bad parameters): their own
# binary, several physics runs of 20-60 s.
trackbench_add_test(nav2_controllers_cli_tests SOURCES nav2_controllers_cli_test.cpp LIBS trackbench_sim)
add_dependencies(nav2_controllers_cli_tests trackbench)
trackbench_test_built_files(nav2_controllers_cli_tests TRACKBENCH_EXE trackbench)
# The predictive controllers (mpc_ltv, nmpc) through the program: their limits and their decay rate.
trackbench_add_test(mpc_cli_tests SOURCES mpc_cli_test.cpp LIBS trackbench_sim)
add_dependencies(mpc_cli_tests trackbench)
trackbench_test_built_files(mpc_cli_tests TRACKBENCH_EXE trackbench)
