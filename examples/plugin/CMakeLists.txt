# The example controller plugin. Standalone, against an installed trackbench:
#   cmake -S examples/plugin -B build-plugin -DCMAKE_PREFIX_PATH=<trackbench prefix>
#   cmake --build build-plugin        # -> build-plugin/polar_plugin.so
# Inside trackbench's own build it is built from the targets directly (for the tests).
cmake_minimum_required(VERSION 3.22)
project(trackbench_example_plugin CXX)
if(NOT TARGET trackbench::plugins)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
  endif()
  find_package(trackbench REQUIRED)
endif()

# A MODULE library is what dlopen loads; no "lib" prefix, so the file is polar_plugin.so.
add_library(polar_plugin MODULE polar_plugin.cpp)
target_link_libraries(polar_plugin PRIVATE trackbench::plugins)
set_target_properties(polar_plugin PROPERTIES PREFIX "")
