# pytest suites of the Python module (python/), run with Debian's interpreter against the build
# tree's package. Each file is one ctest; the CLI ones run the trackbench program.
set(pytest_env
  "PYTHONPATH=${PROJECT_BINARY_DIR}/python"
  "TRACKBENCH_EXE=$<TARGET_FILE:trackbench>"
  "TRACKBENCH_BOARD_EMU=$<TARGET_FILE:trackbench-board-emu>"
  "TRACKBENCH_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  "PYTHONDONTWRITEBYTECODE=1")
# Under TRACKBENCH_SANITIZE the extension module needs the ASan runtime, which Debian's python3
# (not built with it) does not load first: preload the compiler's shared ASan runtime (clang's
# libclang_rt.asan, which holds UBSan's handlers too, or gcc's libasan), and libstdc++ with it
# (python3 does not link libstdc++, and ASan's __cxa_throw interceptor then finds no real one: a
# CHECK failure at the module's first exception). scripts/sanitize, docs/testing.md.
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
  list(APPEND pytest_env "LD_PRELOAD=${libasan} ${libstdcxx}")
endif()
foreach(suite test_module test_env test_cli)
  add_test(NAME python.${suite}
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${suite}.py
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python.${suite} PROPERTIES ENVIRONMENT "${pytest_env}" TIMEOUT 600)
endforeach()
