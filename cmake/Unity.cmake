# Unity ("jumbo") build: each target's C++ sources compiled TRACKBENCH_UNITY_BATCH to a
# translation unit, so the headers every file includes (Eigen, GoogleTest, Bullet, the project's
# own) are parsed once per batch instead of once per file. It halves the CPU time of a cold build
# (docs/testing.md, "Build time").
#
# Why not CMake's own UNITY_BUILD: the units it writes include each source by its absolute path,
# so a unit's text differs between two clones and the compiler cache (ccache, which makes a fresh
# clone's build reuse an earlier clone's objects) hits none of them. The units written here name
# each source relative to the source root, which every target has on its include path, so they are
# the same bytes in every clone; __FILE__ and the debug information come out as in a file-by-file
# build.
#
# A source that cannot share a unit sets SKIP_UNITY_BUILD_INCLUSION (e.g. gcc's
# -Wsubobject-linkage on a class of its header holding a type of its file's anonymous namespace).
# Files in one unit share their anonymous namespaces: two with the same file-scope name do not
# compile together, so helpers tests share live in tests/support.

set(TRACKBENCH_UNITY_BATCH 8)

# Every build-system target of DIR and the folders below it.
function(_trackbench_targets_below dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub ${subdirs})
    _trackbench_targets_below(${sub} below)
    list(APPEND targets ${below})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()

function(_trackbench_unity_target target)
  get_target_property(type ${target} TYPE)
  if(NOT type MATCHES "^(STATIC_LIBRARY|SHARED_LIBRARY|MODULE_LIBRARY|OBJECT_LIBRARY|EXECUTABLE)$")
    return()
  endif()
  get_target_property(dir ${target} SOURCE_DIR)
  get_target_property(sources ${target} SOURCES)
  set(kept "")
  set(joined "")
  foreach(source ${sources})
    set(path ${source})
    if(NOT source MATCHES "^\\$<" AND NOT IS_ABSOLUTE ${source})
      set(path ${dir}/${source})
    endif()
    set(join FALSE)
    if(path MATCHES "\\.cpp$" AND path MATCHES "^${PROJECT_SOURCE_DIR}/")
      get_source_file_property(skip ${path} DIRECTORY ${dir} SKIP_UNITY_BUILD_INCLUSION)
      get_source_file_property(generated ${path} DIRECTORY ${dir} GENERATED)
      get_source_file_property(defines ${path} DIRECTORY ${dir} COMPILE_DEFINITIONS)
      get_source_file_property(options ${path} DIRECTORY ${dir} COMPILE_OPTIONS)
      if(NOT skip AND NOT generated AND NOT defines AND NOT options)
        set(join TRUE)
      endif()
    endif()
    if(join)
      file(RELATIVE_PATH relative ${PROJECT_SOURCE_DIR} ${path})
      list(APPEND joined ${relative})
    else()
      list(APPEND kept ${source})
    endif()
  endforeach()
  list(LENGTH joined count)
  if(count LESS 2)
    return()
  endif()
  set(units "")
  set(index 0)
  while(joined)
    list(SUBLIST joined 0 ${TRACKBENCH_UNITY_BATCH} batch)
    list(LENGTH batch taken)
    list(LENGTH joined left)
    if(taken LESS left)
      list(SUBLIST joined ${taken} -1 joined)
    else()
      set(joined "")
    endif()
    set(text "// Written by cmake/Unity.cmake: sources of ${target} compiled as one unit.\n")
    foreach(relative ${batch})
      string(APPEND text "#include \"${relative}\"\n")
    endforeach()
    set(unit ${PROJECT_BINARY_DIR}/unity/${target}_${index}.cpp)
    file(CONFIGURE OUTPUT ${unit} CONTENT "${text}" @ONLY)  # rewritten only when it changes
    list(APPEND units ${unit})
    math(EXPR index "${index} + 1")
  endwhile()
  set_property(TARGET ${target} PROPERTY SOURCES ${kept} ${units})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
endfunction()

# Called once, at the end of the top-level CMakeLists.txt, when every target is declared.
function(trackbench_unity_build)
  _trackbench_targets_below(${PROJECT_SOURCE_DIR} targets)
  foreach(target ${targets})
    _trackbench_unity_target(${target})
  endforeach()
endfunction()
