# The off-screen renderer. OSMesa (llvmpipe) only: linking libGL as well (OpenGL::GL) sends
# the gl* calls to libGL, GL_VERSION comes back null and frames are black.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)

add_library(trackbench_render STATIC
  camera.cpp
  image.cpp
  mesh.cpp
  recorder.cpp
  renderer.cpp
  settings.cpp
)
add_library(trackbench::render ALIAS trackbench_render)
set_target_properties(trackbench_render PROPERTIES EXPORT_NAME render POSITION_INDEPENDENT_CODE ON)
target_include_directories(trackbench_render PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/trackbench>)
# GL and libpng stay private: no public header of render/ includes them.
target_link_libraries(trackbench_render
  PUBLIC trackbench_core Eigen3::Eigen Threads::Threads
  PRIVATE PkgConfig::OSMESA PNG::PNG)
trackbench_warnings(trackbench_render)
install(TARGETS trackbench_render EXPORT trackbenchTargets)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/trackbench/render
        FILES_MATCHING PATTERN "*.h")
