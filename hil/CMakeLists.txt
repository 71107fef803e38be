# hil: the UDP bridge to the board (protocol, socket, link supervision, pacing, faults) and the
# board emulator. Only this folder includes socket headers.
find_package(ZLIB REQUIRED)
# libcrypto for HMAC-SHA256 and the nonces (Debian: libssl-dev).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(Threads REQUIRED)

trackbench_library(trackbench_hil hil
  auth.cpp
  bridge.cpp
  faults.cpp
  link.cpp
  pacer.cpp
  protocol.cpp
  remote_controller.cpp
  remote_plant.cpp
  udp_socket.cpp
)
# The controllers' interface: RemoteController is a trackbench::Controller (the loop's side).
target_link_libraries(trackbench_hil PUBLIC trackbench_core trackbench_controllers PRIVATE ZLIB::ZLIB OpenSSL::Crypto)

# The emulator runs the controllers and the motor model as the board would: the testbed (sim)
# never needs it, so it is a library of its own.
add_library(trackbench_board_emulator STATIC board_emulator.cpp)
target_link_libraries(trackbench_board_emulator PUBLIC trackbench_hil trackbench_controllers)
trackbench_warnings(trackbench_board_emulator)

add_executable(trackbench-board-emu ${PROJECT_SOURCE_DIR}/apps/board_emu.cpp)
target_link_libraries(trackbench-board-emu PRIVATE trackbench_board_emulator CLI11::CLI11
                      Threads::Threads)
trackbench_warnings(trackbench-board-emu)
install(TARGETS trackbench-board-emu)
