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
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 RUN_SERIAL ${serial})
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

set(areas core controllers plugins sim render hil experiments identification)
foreach(area ${areas})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

# The installed package works from another project (slow-ish: a configure and build).
add_test(NAME package.find_package_consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/find_package_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(package.find_package_consumer PROPERTIES TIMEOUT 600)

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
