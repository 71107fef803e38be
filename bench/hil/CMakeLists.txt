# Loopback round-trip measurement of the HIL bridge against the board emulator (in-process).
if(TARGET trackbench_board_emulator)
  find_package(Threads REQUIRED)
  add_executable(trackbench-hil-rtt hil_rtt.cpp)
  target_link_libraries(trackbench-hil-rtt PRIVATE trackbench_board_emulator CLI11::CLI11
                        Threads::Threads)
  trackbench_warnings(trackbench-hil-rtt)
endif()
