# The Python module `trackbench` and the trackbench program's embedded interpreter, from one set of
# bindings (bindings.cpp). Optional: skipped with a message when pybind11 or Python's development
# files are missing (scripts/setup installs pybind11-dev, python3-dev and python3-pytest, so CI
# always builds it). Point CMake at Debian's interpreter, the one with numpy:
#   -DPython_EXECUTABLE=/usr/bin/python3
#
# Build tree: build/python/trackbench/ holds the package (links to python/trackbench/*.py) and
# _trackbench*.so, so `PYTHONPATH=build/python /usr/bin/python3 -c 'import trackbench'` works.
# Installed: into TRACKBENCH_PYTHON_INSTALL_DIR under the prefix (Debian's
# lib/python3.X/dist-packages, on sys.path for the /usr/local prefix; for another prefix add
# <prefix>/lib/python3.X/dist-packages to PYTHONPATH).
# Debian's interpreter unless told otherwise: a python3 earlier on PATH (pyenv) has no numpy.
# A cache entry, so that tests/python and bench/python see the same interpreter.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python interpreter (Debian's, with numpy)")
endif()
find_package(Python 3 COMPONENTS Interpreter Development)
if(Python_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "trackbench: Python module skipped (needs python3-dev and pybind11-dev: scripts/setup)")
  set(TRACKBENCH_PYTHON OFF PARENT_SCOPE)
  return()
endif()
set(TRACKBENCH_PYTHON ON PARENT_SCOPE)
set(TRACKBENCH_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "where the trackbench Python package is installed, relative to the prefix")
if(IS_ABSOLUTE "${TRACKBENCH_PYTHON_INSTALL_DIR}")
  set(python_install_abs "${TRACKBENCH_PYTHON_INSTALL_DIR}")
else()
  set(python_install_abs "${CMAKE_INSTALL_PREFIX}/${TRACKBENCH_PYTHON_INSTALL_DIR}")
endif()
set(package_dir ${PROJECT_BINARY_DIR}/python/trackbench)
set(package_sources __init__.py env.py)

# The bindings, compiled once for both uses.
add_library(trackbench_python_bindings OBJECT bindings.cpp)
set_target_properties(trackbench_python_bindings PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden)
target_link_libraries(trackbench_python_bindings PUBLIC trackbench_sim trackbench_plugins pybind11::pybind11)
trackbench_warnings(trackbench_python_bindings)

# (a) The extension module, next to the pure-Python package in the build tree.
pybind11_add_module(trackbench_python_module MODULE module.cpp)
set_target_properties(trackbench_python_module PROPERTIES OUTPUT_NAME _trackbench LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(trackbench_python_module PRIVATE trackbench_python_bindings)
trackbench_warnings(trackbench_python_module)
file(MAKE_DIRECTORY ${package_dir})
foreach(f ${package_sources})
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/trackbench/${f} ${package_dir}/${f} SYMBOLIC)
endforeach()
install(TARGETS trackbench_python_module LIBRARY DESTINATION ${TRACKBENCH_PYTHON_INSTALL_DIR}/trackbench)
install(FILES trackbench/__init__.py trackbench/env.py DESTINATION ${TRACKBENCH_PYTHON_INSTALL_DIR}/trackbench)

# (b) The embedded module for the trackbench program (apps/), which starts its interpreter only
# when a scenario lists a .py plugin.
add_library(trackbench_python_embed STATIC embed.cpp)
set_target_properties(trackbench_python_embed PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden)
target_include_directories(trackbench_python_embed PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(trackbench_python_embed PUBLIC trackbench_python_bindings pybind11::embed)
target_compile_definitions(trackbench_python_embed PRIVATE
  TRACKBENCH_PYTHON_BUILD_DIR="${PROJECT_BINARY_DIR}/python"
  TRACKBENCH_PYTHON_INSTALL_DIR="${python_install_abs}")
trackbench_warnings(trackbench_python_embed)
