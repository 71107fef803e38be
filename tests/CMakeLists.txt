find_package(GTest REQUIRED)
include(GoogleTest)

# Each area keeps its own tests; trackbench_add_test() makes one GoogleTest binary and registers
# every TEST in it with ctest.
# SERIAL: the binary's tests run alone (timing-sensitive ones: a loaded machine would skew them).
function(trackbench_add_test name)
  cmake_parse_arguments(T "SERIAL" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} trackbench_test_paths GTest::gtest GTest::gtest_main)
  trackbench_warnings(${name})
  set(serial FALSE)
  if(T_SERIAL)
    set(serial TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 600 RUN_SERIAL ${serial})
endfunction()

# Programs and plugins a test binary runs, as compile definitions NAME="path from the build root"
# (tests/support/test_paths.h: built(NAME) gives the absolute path at run time). Arguments: pairs
# NAME target. An absolute path in a definition would make the object differ in every clone and
# defeat the compiler cache.
function(trackbench_test_built_files test_target)
  set(pairs ${ARGN})
  while(pairs)
    list(POP_FRONT pairs name target)
    target_compile_definitions(${test_target} PRIVATE
      ${name}="$<PATH:RELATIVE_PATH,$<TARGET_FILE:${target}>,${PROJECT_BINARY_DIR}>")
  endwhile()
endfunction()

# Under TRACKBENCH_SANITIZE an extension module needs the ASan runtime, which Debian's python3 (not
# built with it) does not load first: the pytest suites and the installed-copy test preload the
# compiler's shared ASan runtime (clang's libclang_rt.asan, which holds UBSan's handlers too, or
# gcc's libasan), and libstdc++ with it (python3 does not link libstdc++, and ASan's __cxa_throw
# interceptor then finds no real one: a CHECK failure at the module's first exception). Only
# python3 gets it: a program linked with its own runtime refuses a second one.
set(TRACKBENCH_TEST_ASAN_PRELOAD "")
if(TRACKBENCH_SANITIZE)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    set(asan_runtime libclang_rt.asan-${CMAKE_SYSTEM_PROCESSOR}.so)
  else()
    set(asan_runtime libasan.so)
  endif()
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=${asan_runtime}
                  OUTPUT_VARIABLE libasan OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
                  OUTPUT_VARIABLE libstdcxx OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT EXISTS "${libasan}")
    message(FATAL_ERROR "the ASan runtime ${asan_runtime} of ${CMAKE_CXX_COMPILER} is not installed (scripts/setup)")
  endif()
  set(TRACKBENCH_TEST_ASAN_PRELOAD "${libasan} ${libstdcxx}")
endif()

set(areas core controllers plugins sim render hil experiments identification solvers)
foreach(area ${areas})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

# The installed copy as a user gets it, with the source and build trees hidden (tests/install/):
# `cmake --install` to a prefix that is then moved, and the Debian package (cpack -G DEB) unpacked.
# Each runs every documented command from the copy, builds a plugin and a find_package(trackbench)
# consumer against it (with the sanitizer flags of a sanitized build), and breaks a copy of it.
# Label `install`; root and unshare -m are needed (CI runs as root), else the tests fail saying so.
set(install_test_env "")
if(TRACKBENCH_TEST_ASAN_PRELOAD)
  # The installed Python module under Debian's python3 needs the ASan runtime first.
  set(install_test_env "TRACKBENCH_TEST_PYTHON_PRELOAD=${TRACKBENCH_TEST_ASAN_PRELOAD}")
endif()
foreach(mode prefix deb)
  set(name install.relocated_prefix)
  if(mode STREQUAL "deb")
    set(name install.deb_package)
  endif()
  add_test(NAME ${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/installed_copy_test.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR} ${mode})
  # One at a time: both install from this build (install_manifest.txt), and each builds two projects.
  set_tests_properties(${name} PROPERTIES TIMEOUT 600 LABELS install RESOURCE_LOCK trackbench_install
                       ENVIRONMENT "${install_test_env}")
endforeach()

# The shipped scenarios and motor file, damaged 300 ways (deterministic from the seed), each run
# through the CLI: exit 0, 2, 3 (HIL only) or 4 (non-finite, documented), never a signal or a
# hang; every refusal one line FILE:LINE: key: and nothing written (tests/mutation/).
add_test(NAME mutation.shipped_scenarios
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/mutation/scenario_mutations.py
                 --trackbench $<TARGET_FILE:trackbench> --source ${PROJECT_SOURCE_DIR}
                 --work ${PROJECT_BINARY_DIR}/test-output/mutation --count 300 --seed 1 --jobs 2)
set_tests_properties(mutation.shipped_scenarios PROPERTIES TIMEOUT 900 PROCESSORS 2)

# The Python module and environment (pytest), when the module is built.
if(TRACKBENCH_PYTHON)
  add_subdirectory(python)
endif()
