# The install layout, relative to the prefix, and the relative paths the binaries use to find
# their own files at run time (sim/install_paths.h, python/embed.cpp). Nothing absolute is
# compiled in: an installed prefix can be moved, and a build's objects do not depend on where the
# clone is (ccache hits across clones). A build tree is found at run time from the marker that
# trackbench_write_build_marker() writes at its root.
foreach(dir CMAKE_INSTALL_BINDIR CMAKE_INSTALL_DATADIR)
  if(IS_ABSOLUTE "${${dir}}")
    message(FATAL_ERROR "${dir}=${${dir}}: trackbench's install is relocatable, so the folder must be "
                        "relative to the prefix")
  endif()
endforeach()
set(TRACKBENCH_INSTALL_DATADIR "${CMAKE_INSTALL_DATADIR}/trackbench")
# Empty: Debian's folder for the prefix, chosen when installing (python/CMakeLists.txt).
set(TRACKBENCH_PYTHON_SITE_DIR "" CACHE STRING
    "where the trackbench Python package is installed, relative to the prefix (empty: lib/python3/dist-packages \
for the prefix /usr, as Debian's packages, else lib/python3.X/dist-packages)")
if(IS_ABSOLUTE "${TRACKBENCH_PYTHON_SITE_DIR}")
  message(FATAL_ERROR "TRACKBENCH_PYTHON_SITE_DIR=${TRACKBENCH_PYTHON_SITE_DIR}: must be relative to the prefix")
endif()

# trackbench_relative_path(OUT FROM TO): the path from the folder FROM to the folder TO, both
# relative to the prefix ("bin", "share/trackbench" -> "../share/trackbench").
function(trackbench_relative_path out from to)
  file(RELATIVE_PATH rel "/prefix/${from}" "/prefix/${to}")
  set(${out} "${rel}" PARENT_SCOPE)
endfunction()

# The build tree's marker (not installed): the source tree it was configured from, and the
# folder of its Python package. Binaries of this tree find it by walking up from their folder.
function(trackbench_write_build_marker python_dir)
  file(CONFIGURE OUTPUT "${PROJECT_BINARY_DIR}/trackbench-build-tree.txt" CONTENT
"# A trackbench build tree: its binaries read their models, scenarios and scripts from the
# source tree below (sim/install_paths.h). Written by CMake, never installed.
source_dir=${PROJECT_SOURCE_DIR}
python_dir=${python_dir}
")
endfunction()
