# The Debian package (docs/testing.md, "Installing"): in the build folder,
#   cpack -G DEB                   # -> trackbench_<version>_<arch>.deb, prefix /usr
#   dpkg -i trackbench_*.deb       # or apt-get install ./trackbench_*.deb, which fetches Depends
# The package is the `cmake --install` of this build at the prefix /usr, so the program, the
# libraries and headers (find_package(trackbench)), the data folder and the Python module (in
# /usr/lib/python3/dist-packages, python/CMakeLists.txt) are where Debian's tools look for them.
set(CPACK_PACKAGE_NAME trackbench)
set(CPACK_PACKAGE_VENDOR "trackbench")
set(CPACK_PACKAGE_CONTACT "trackbench maintainers <trackbench@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "${PROJECT_DESCRIPTION}
 The trackbench program (run, compare, experiment, identify, ...), the board
 emulator, the Python module, the shipped models and scenarios, and the static
 libraries and headers for find_package(trackbench) and controller plugins.")

# Debian 12's runtime packages: those of the shared libraries the program, the board emulator and
# the Python module link (readelf NEEDED, then dpkg -S; tests/install checks that every one of
# them is here), and what the scripts the program runs import. Named, not computed with
# dpkg-shlibdeps, so that making the package needs nothing beyond CMake.
set(trackbench_deb_depends
  libc6 libgcc-s1 libstdc++6 zlib1g libssl3
  libbullet3.24 liburdfdom-model3.0 libconsole-bridge1.0 libtinyxml2.6.2v5 libyaml-cpp0.7 libassimp5 libexpat1
  libsdformat12-12 libignition-math6-6
  libosmesa6 libfreetype6 libdeflate0 fonts-dejavu-core
  python3-numpy python3-scipy python3-matplotlib python3-jinja2)
if(TRACKBENCH_PYTHON)
  # The module and the embedded interpreter are built for this Python only.
  math(EXPR next_minor "${TRACKBENCH_PYTHON_MINOR} + 1")
  list(APPEND trackbench_deb_depends "libpython3.${TRACKBENCH_PYTHON_MINOR}" "python3 (>= 3.${TRACKBENCH_PYTHON_MINOR})"
       "python3 (<< 3.${next_minor})")
else()
  list(APPEND trackbench_deb_depends python3)
endif()
list(JOIN trackbench_deb_depends ", " CPACK_DEBIAN_PACKAGE_DEPENDS)
# Building against the package (find_package, plugins) needs the libraries' development files; the
# Slurm scripts need a Slurm client.
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "cmake, g++, pkg-config, libbullet-dev, libeigen3-dev, liburdfdom-dev, \
libassimp-dev, libexpat1-dev, libsdformat-dev, libyaml-cpp-dev, libosmesa6-dev, libfreetype-dev, libdeflate-dev, zlib1g-dev, libssl-dev, slurm-client")
include(CPack)
