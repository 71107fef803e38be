# The Python controller's cost against the built-in (prints; not a test): cmake --build build --target bench-python
if(TRACKBENCH_PYTHON)
  add_custom_target(bench-python
    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python
            ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/controller_bench.py
    DEPENDS trackbench_python_module USES_TERMINAL)
endif()
