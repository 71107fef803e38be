cmake_minimum_required(VERSION 3.22)
project(trackbench VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Testbed for trajectory-tracking controllers of differential-drive robots")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TRACKBENCH_WERROR "Treat compiler warnings as errors" OFF)
option(TRACKBENCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TRACKBENCH_BUILD_TESTS "Build the test suite" ON)
option(TRACKBENCH_BUILD_BENCH "Build the Google Benchmark binaries" ON)
option(TRACKBENCH_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; docs/testing.md)" OFF)

option(TRACKBENCH_CCACHE "Compile through ccache when it is installed (scripts/setup installs it)" ON)

# A compiler cache, so that a second build of the same sources (a fresh clone, another build
# folder, CI after a session) compiles nothing it has compiled before. base_dir makes the paths
# ccache hashes relative to the source tree and hash_dir leaves the build folder's own path out,
# so two clones in different folders share one cache; no compile definition holds an absolute
# path for the same reason (tests/support/test_paths.h). docs/testing.md, "Build time".
if(TRACKBENCH_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(TRACKBENCH_CCACHE_PROGRAM ccache)
  if(TRACKBENCH_CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env "CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}"
        CCACHE_NOHASHDIR=true ${TRACKBENCH_CCACHE_PROGRAM})
  endif()
endif()

# Unity build: each target's sources compiled eight to a translation unit (cmake/Unity.cmake).
option(TRACKBENCH_UNITY_BUILD "Compile each target's sources eight files to a translation unit" ON)
include(cmake/Unity.cmake)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(cmake/InstallLayout.cmake)

# ---- dependencies: Debian packages only (scripts/setup installs them) ---------------------------
find_package(PkgConfig REQUIRED)
# Double-precision Bullet. Debian's BulletConfig.cmake and CMake's FindBullet both give the
# single-precision libraries; the pkg-config module gives the -float64 set together with
# -DBT_USE_DOUBLE_PRECISION. Mixing the two links and then crashes (tests/sim assert the size).
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED CONFIG)  # no version file: do not ask for a version
# URDF meshes (STL, OBJ, COLLADA); only sim/mesh_file.cpp includes it. Debian's config finds draco.
find_package(assimp REQUIRED CONFIG)
# A streaming XML parser for the COLLADA pre-scan (sim/collada_guard.cpp), which must read a file
# nested 200 000 deep without recursing: TinyXML (the URDF's) recurses, pugixml is inside assimp.
find_package(EXPAT REQUIRED)
# SDF models (Gazebo's model.sdf); only sim/sdf_model.cpp includes it. Debian 12: sdformat 12.3.
find_package(sdformat12 REQUIRED)
find_package(yaml-cpp REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)

function(trackbench_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                         -Wno-sign-conversion)
  if(TRACKBENCH_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  # gcc 12 with -fsanitize=address at -O1 warns "may be used uninitialized" inside libstdc++'s
  # own <regex> (std::function in _State), a false positive that the sanitizer's instrumentation
  # brings out. Still shown, no longer fatal there.
  if(TRACKBENCH_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-error=maybe-uninitialized)
  endif()
endfunction()

# The folders of installed headers (include/trackbench/<folder>/*.h).
set(TRACKBENCH_HEADER_DIRS core controllers plugins sim hil render experiments identification solvers)
# The same layout in the build tree, so that code outside the project includes the headers as it
# would from an installed package, <trackbench/plugins/plugin.h> (examples/plugin): one link per
# folder (a link to the whole tree would loop through the build folder inside it).
foreach(dir ${TRACKBENCH_HEADER_DIRS})
  file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/include/trackbench)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${dir} ${PROJECT_BINARY_DIR}/include/trackbench/${dir} SYMBOLIC)
endforeach()

# One of trackbench's libraries: static, exported as trackbench::<export_name>, with the repository
# root as its include root (headers are included as "core/types.h", "sim/world.h", ...); outside
# the tree also as <trackbench/core/types.h>, the documented form.
function(trackbench_library target export_name)
  add_library(${target} STATIC ${ARGN})
  add_library(trackbench::${export_name} ALIAS ${target})
  if(TRACKBENCH_FUZZ AND export_name IN_LIST TRACKBENCH_FUZZ_COVERED)
    target_compile_options(${target} PRIVATE ${TRACKBENCH_FUZZ_COVERAGE_FLAGS})
  endif()
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/trackbench>)
  trackbench_warnings(${target})
  if(TRACKBENCH_SANITIZE)
    target_compile_options(${target} INTERFACE "$<INSTALL_INTERFACE:${TRACKBENCH_SANITIZE_COMPILE_FLAGS}>")
    target_link_options(${target} INTERFACE "$<INSTALL_INTERFACE:${TRACKBENCH_SANITIZE_LINK_FLAGS}>")
  endif()
  install(TARGETS ${target} EXPORT trackbenchTargets)
endfunction()

# ASan + UBSan (docs/testing.md). Every target of the build gets the flags; the exported libraries
# carry them in their interface, so a find_package(trackbench) consumer of a sanitized install is
# compiled and linked the same way (its static libraries need the sanitizer runtimes at link time).
# Undefined behaviour is fatal (-fno-sanitize-recover), not a line in a log nobody reads.
set(TRACKBENCH_SANITIZE_COMPILE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
set(TRACKBENCH_SANITIZE_LINK_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined)
if(TRACKBENCH_SANITIZE)
  add_compile_options(${TRACKBENCH_SANITIZE_COMPILE_FLAGS})
  add_link_options(${TRACKBENCH_SANITIZE_LINK_FLAGS})
endif()
# libFuzzer targets (fuzz/, clang only): every target gets the sanitizers; the libraries the
# fuzzers run (TRACKBENCH_FUZZ_COVERED) and the fuzz targets get libFuzzer's coverage
# instrumentation as well, so the fuzzers see inside the loaders; only fuzz_* link libFuzzer
# itself. The rest (identification, rendering, experiments, the programs, the tests) is left
# without it: it slows the sanitized suite that shares this build (scripts/build-clang), and
# identification's fits by a factor the tests' time bounds did not survive.
set(TRACKBENCH_FUZZ_COVERED core controllers plugins sim hil)
set(TRACKBENCH_FUZZ_COVERAGE_FLAGS -fsanitize=fuzzer-no-link)
if(TRACKBENCH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TRACKBENCH_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -gline-tables-only)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined)
endif()

# ---- the testbed ----------------------------------------------------------------------------------
add_subdirectory(core)
add_subdirectory(solvers)  # the dense QP solver (Eigen only; docs/solver.md)
add_subdirectory(controllers)
add_subdirectory(plugins)
add_subdirectory(sim)
add_subdirectory(render)
add_subdirectory(hil)
add_subdirectory(experiments)
add_subdirectory(identification)
add_subdirectory(python)  # optional: the Python module and the program's embedded interpreter
add_subdirectory(apps)

if(TRACKBENCH_BUILD_TESTS OR TRACKBENCH_FUZZ)
  add_subdirectory(tests/support)  # where a test or fuzz binary finds the trees (test_paths.h)
endif()
if(TRACKBENCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(examples/plugin)
  add_subdirectory(tests)
endif()
if(TRACKBENCH_BUILD_TESTS OR TRACKBENCH_FUZZ)
  add_subdirectory(fuzz)  # the replay tests in every build, the libFuzzer binaries with TRACKBENCH_FUZZ
endif()
if(TRACKBENCH_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# The build tree's binaries find the source tree's data and the build's Python package from this.
if(TRACKBENCH_PYTHON)
  trackbench_write_build_marker(${PROJECT_BINARY_DIR}/python)
else()
  trackbench_write_build_marker("")
endif()

if(TRACKBENCH_UNITY_BUILD)
  trackbench_unity_build()
endif()

# ---- install and find_package(trackbench) ---------------------------------------------------------
# The data folder (<prefix>/share/trackbench) is the source tree's layout: models/, scenarios/,
# scripts/ (what the program runs, the board script, the Slurm jobs) and examples/, so that the
# paths the README gives work against either (sim/install_paths.h).
install(DIRECTORY ${TRACKBENCH_HEADER_DIRS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/trackbench
        FILES_MATCHING PATTERN "*.h")
install(DIRECTORY models scenarios DESTINATION ${TRACKBENCH_INSTALL_DATADIR})
install(PROGRAMS scripts/plot.py scripts/plot_identification.py scripts/report.py scripts/experiment_stats.py
                 scripts/identify_board
        DESTINATION ${TRACKBENCH_INSTALL_DATADIR}/scripts)
install(FILES scripts/report.html.j2 DESTINATION ${TRACKBENCH_INSTALL_DATADIR}/scripts)
install(PROGRAMS scripts/slurm/experiment.sbatch scripts/slurm/merge.sbatch scripts/slurm/submit
        DESTINATION ${TRACKBENCH_INSTALL_DATADIR}/scripts/slurm)
install(DIRECTORY examples DESTINATION ${TRACKBENCH_INSTALL_DATADIR} PATTERN __pycache__ EXCLUDE)
install(EXPORT trackbenchTargets NAMESPACE trackbench::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/trackbench)
configure_package_config_file(cmake/trackbenchConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/trackbenchConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/trackbench)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/trackbenchConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/trackbenchConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/trackbenchConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/trackbench)

# ---- the Debian package: cpack -G DEB (cmake/Packaging.cmake) ---------------------------------------
include(cmake/Packaging.cmake)
