# The Python module `trackbench` and the trackbench program's embedded interpreter, from one set of
# bindings (bindings.cpp). Optional: skipped with a message when pybind11 or Python's development
# files are missing (scripts/setup installs pybind11-dev, python3-dev and python3-pytest, so CI
# always builds it). Point CMake at Debian's interpreter, the one with numpy:
#   -DPython_EXECUTABLE=/usr/bin/python3
#
# Build tree: build/python/trackbench/ holds the package (links to python/trackbench/*.py) and
# _trackbench*.so, so `PYTHONPATH=build/python /usr/bin/python3 -c 'import trackbench'` works.
# Installed: into TRACKBENCH_PYTHON_SITE_DIR under the prefix (cmake/InstallLayout.cmake), by
# default the folder Debian's python3 reads for the prefix: lib/python3/dist-packages for /usr
# (the Debian package, cmake/Packaging.cmake), lib/python3.X/dist-packages for any other (on
# sys.path for /usr/local; for another prefix add it to PYTHONPATH). The program's embedded
# interpreter finds the package relative to the program, wherever the prefix is moved.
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
if(NOT Python_VERSION_MAJOR EQUAL 3)
  message(FATAL_ERROR "trackbench: the Python module needs Python 3, found ${Python_VERSION}")
endif()
set(TRACKBENCH_PYTHON_MINOR ${Python_VERSION_MINOR} PARENT_SCOPE)  # the package's Depends
set(versioned_site "lib/python3.${Python_VERSION_MINOR}/dist-packages")
set(debian_site "lib/python3/dist-packages")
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
# The folder is chosen when installing, from the prefix then given (cpack installs at /usr
# whatever the build was configured with): the \${...} below is read by cmake_install.cmake.
if(TRACKBENCH_PYTHON_SITE_DIR)
  install(CODE "set(trackbench_python_site \"${TRACKBENCH_PYTHON_SITE_DIR}\")")
else()
  install(CODE "if(CMAKE_INSTALL_PREFIX STREQUAL \"/usr\")
    set(trackbench_python_site ${debian_site})
  else()
    set(trackbench_python_site ${versioned_site})
  endif()")
endif()
install(TARGETS trackbench_python_module LIBRARY DESTINATION "\${trackbench_python_site}/trackbench")
install(FILES trackbench/__init__.py trackbench/env.py DESTINATION "\${trackbench_python_site}/trackbench")

# (b) The embedded module for the trackbench program (apps/), which starts its interpreter only
# when a scenario lists a .py plugin.
add_library(trackbench_python_embed STATIC embed.cpp)
set_target_properties(trackbench_python_embed PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden)
target_include_directories(trackbench_python_embed PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(trackbench_python_embed PUBLIC trackbench_python_bindings pybind11::embed)
# Where an installed program looks for the package, relative to its folder: the folders the
# install may have chosen (above), ':'-separated. A build tree's program finds the build's
# package from the marker (sim/install_paths.h).
if(TRACKBENCH_PYTHON_SITE_DIR)
  set(sites ${TRACKBENCH_PYTHON_SITE_DIR})
else()
  set(sites ${versioned_site} ${debian_site})
endif()
set(python_from_program "")
foreach(site ${sites})
  trackbench_relative_path(rel "${CMAKE_INSTALL_BINDIR}" "${site}")
  list(APPEND python_from_program "${rel}")
endforeach()
list(JOIN python_from_program ":" python_from_program)
target_compile_definitions(trackbench_python_embed PRIVATE TRACKBENCH_PYTHON_FROM_PROGRAM="${python_from_program}")
trackbench_warnings(trackbench_python_embed)
