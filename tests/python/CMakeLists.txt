# pytest suites of the Python module (python/), run with Debian's interpreter against the build
# tree's package. Each file is one ctest; the CLI ones run the trackbench program.
set(pytest_env
  "PYTHONPATH=${PROJECT_BINARY_DIR}/python"
  "TRACKBENCH_EXE=$<TARGET_FILE:trackbench>"
  "TRACKBENCH_BOARD_EMU=$<TARGET_FILE:trackbench-board-emu>"
  "TRACKBENCH_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  "PYTHONDONTWRITEBYTECODE=1")
# A sanitized build: Debian's python3 gets the ASan runtime first (tests/CMakeLists.txt).
if(TRACKBENCH_TEST_ASAN_PRELOAD)
  list(APPEND pytest_env "LD_PRELOAD=${TRACKBENCH_TEST_ASAN_PRELOAD}")
endif()
foreach(suite test_module test_env test_cli)
  add_test(NAME python.${suite}
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${suite}.py
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python.${suite} PROPERTIES ENVIRONMENT "${pytest_env}" TIMEOUT 600)
endforeach()
