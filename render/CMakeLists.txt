# The off-screen renderer. OSMesa (llvmpipe) only: linking libGL as well (OpenGL::GL) sends
# the gl* calls to libGL, GL_VERSION comes back null and frames are black.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)

trackbench_library(trackbench_render render
  camera.cpp
  image.cpp
  mesh.cpp
  recorder.cpp
  renderer.cpp
  settings.cpp
)
# GL and libpng stay private: no public header of render/ includes them.
target_link_libraries(trackbench_render
  PUBLIC trackbench_core Eigen3::Eigen Threads::Threads
  PRIVATE PkgConfig::OSMESA PNG::PNG)
