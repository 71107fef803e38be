# pytest suites of the Python module (python/), run with Debian's interpreter against the build
# tree's package. Each file is one ctest; the CLI ones run the trackbench program.
set(pytest_env
  "PYTHONPATH=${PROJECT_BINARY_DIR}/python"
  "TRACKBENCH_EXE=$<TARGET_FILE:trackbench>"
  "TRACKBENCH_BOARD_EMU=$<TARGET_FILE:trackbench-board-emu>"
  "TRACKBENCH_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  "PYTHONDONTWRITEBYTECODE=1")
foreach(suite test_module test_env test_cli)
  add_test(NAME python.${suite}
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${suite}.py
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python.${suite} PROPERTIES ENVIRONMENT "${pytest_env}" TIMEOUT 600)
endforeach()
