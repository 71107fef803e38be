find_package(Threads REQUIRED)
# SERIAL: the loopback and run tests assert stop latencies of tens of milliseconds, which a
# machine busy with other tests (and this VM's ~100 ms stalls under load) can exceed.
trackbench_add_test(hil_tests SERIAL
  SOURCES protocol_test.cpp link_test.cpp faults_test.cpp pacer_test.cpp decoder_random_test.cpp
          loopback_test.cpp hil_run_test.cpp
  # hil_run_test.cpp runs whole scenarios through run_scenario: it needs the testbed (sim).
  LIBS trackbench_sim trackbench_board_emulator Threads::Threads)

# The HIL link through the command line (issue 13): trackbench and trackbench-board-emu, each in
# a process of its own. Registered as hil.cli.<Test>, so `ctest -R hil` runs them.
add_executable(hil_cli_tests cli_hil_test.cpp)
target_link_libraries(hil_cli_tests PRIVATE trackbench_hil trackbench_test_paths Threads::Threads GTest::gtest GTest::gtest_main)
trackbench_test_built_files(hil_cli_tests TRACKBENCH_EXE trackbench BOARD_EMU_EXE trackbench-board-emu)
trackbench_warnings(hil_cli_tests)
add_dependencies(hil_cli_tests trackbench trackbench-board-emu)
# RUN_SERIAL: one of them keeps every core busy on purpose, which would skew the timing of
# whatever ran beside it.
# LABELS timing: scripts/sanitize leaves them out (their latency bounds do not survive the
# sanitizers' slow-down).
gtest_discover_tests(hil_cli_tests TEST_PREFIX "hil.cli." DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE LABELS timing)

# The "external process" path of docs/writing-a-controller.md: examples/hil_process/kanayama_board.py,
# a stand-in board in standard-library Python, plays controller_on_board; the run must give the
# all-simulated kanayama run's trajectory.csv byte for byte. Own port (--port 0), timeouts on
# every wait, the script killed at the end.
add_test(NAME hil.external_process
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/external_process_test.py
                 $<TARGET_FILE:trackbench> ${PROJECT_SOURCE_DIR})
set_tests_properties(hil.external_process PROPERTIES TIMEOUT 300)
