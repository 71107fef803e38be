find_package(Threads REQUIRED)
trackbench_add_test(hil_tests
  SOURCES protocol_test.cpp link_test.cpp faults_test.cpp pacer_test.cpp decoder_random_test.cpp
          loopback_test.cpp hil_run_test.cpp
  # hil_run_test.cpp runs whole scenarios through run_scenario: it needs the testbed (sim).
  LIBS trackbench_sim trackbench_board_emulator Threads::Threads)

# libFuzzer target for the decoder: clang only, opt-in. The decoder is compiled into the fuzzer
# itself so it carries the coverage instrumentation. ctest runs it for a bounded time.
option(TRACKBENCH_FUZZ "Build the libFuzzer target for the HIL decoder (clang only)" OFF)
if(TRACKBENCH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TRACKBENCH_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  find_package(ZLIB REQUIRED)
  add_executable(hil_decode_fuzz decode_fuzz.cpp ${PROJECT_SOURCE_DIR}/hil/protocol.cpp)
  target_include_directories(hil_decode_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(hil_decode_fuzz PRIVATE -fsanitize=fuzzer,address,undefined -g)
  target_link_options(hil_decode_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(hil_decode_fuzz PRIVATE ZLIB::ZLIB)
  trackbench_warnings(hil_decode_fuzz)
  add_test(NAME hil_decode_fuzz
           COMMAND hil_decode_fuzz -max_total_time=30 -rss_limit_mb=1024 -seed=1)
  set_tests_properties(hil_decode_fuzz PROPERTIES TIMEOUT 120)
endif()
