# The off-screen renderer. OSMesa (llvmpipe) only: linking libGL as well (OpenGL::GL) sends
# the gl* calls to libGL, GL_VERSION comes back null and frames are black.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
# PNG files: our own container around libdeflate (render/image.cpp), faster than libpng + zlib.
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
# Labels: FreeType rasterises the glyphs; the font file is found at run time (render/text.h).
pkg_check_modules(FREETYPE REQUIRED IMPORTED_TARGET freetype2)
find_package(Threads REQUIRED)

trackbench_library(trackbench_render render
  camera.cpp
  image.cpp
  mesh.cpp
  overlay.cpp
  polyline.cpp
  recorder.cpp
  renderer.cpp
  settings.cpp
  text.cpp
)
# Each holds a type of its anonymous namespace in a class of its header (Font::Impl,
# Renderer::Impl, RunRecorder::Impl): fine in a file of its own, gcc's -Wsubobject-linkage in a unity unit.
set_source_files_properties(recorder.cpp renderer.cpp text.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# GL, libdeflate and FreeType stay private: no public header of render/ includes them.
target_link_libraries(trackbench_render
  PUBLIC trackbench_core Eigen3::Eigen Threads::Threads
  PRIVATE PkgConfig::OSMESA PkgConfig::LIBDEFLATE PkgConfig::FREETYPE)
