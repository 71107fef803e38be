# Fuzz targets (docs/testing.md, "Fuzzing"). Each target is one file defining
# LLVMFuzzerTestOneInput, built two ways:
# - in every build with tests, linked with replay_main.cpp into fuzz_replay_<target>: ctest
#   fuzz.<target>.replay runs it over every file of corpus/<target> (the seeds) and
#   regressions/<target> (every input that ever crashed), so the gcc build checks them too;
# - with TRACKBENCH_FUZZ=ON (clang; the whole build then carries ASan + UBSan, and the libraries
#   the fuzzers run libFuzzer's coverage instrumentation: TRACKBENCH_FUZZ_COVERED), linked with
#   libFuzzer into fuzz_<target>. scripts/fuzz builds and runs them.
add_library(trackbench_fuzz_support STATIC fuzz_support.cpp)
target_include_directories(trackbench_fuzz_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trackbench_fuzz_support PUBLIC trackbench_core trackbench_test_paths)
trackbench_warnings(trackbench_fuzz_support)

set(fuzz_targets hil_decode scenario_yaml scenario_set urdf mesh)
set(hil_decode_libs trackbench_hil)
set(scenario_yaml_libs trackbench_sim)
set(scenario_set_libs trackbench_sim)
set(urdf_libs trackbench_sim)
set(mesh_libs trackbench_sim)

if(TRACKBENCH_FUZZ)
  add_custom_target(fuzzers)
endif()
foreach(t ${fuzz_targets})
  if(TRACKBENCH_BUILD_TESTS)
    add_executable(fuzz_replay_${t} ${t}.cpp replay_main.cpp)
    target_link_libraries(fuzz_replay_${t} PRIVATE trackbench_fuzz_support ${${t}_libs})
    trackbench_warnings(fuzz_replay_${t})
    add_test(NAME fuzz.${t}.replay
             COMMAND fuzz_replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
    set_tests_properties(fuzz.${t}.replay PROPERTIES TIMEOUT 300)
  endif()
  if(TRACKBENCH_FUZZ)
    add_executable(fuzz_${t} ${t}.cpp)
    target_compile_options(fuzz_${t} PRIVATE ${TRACKBENCH_FUZZ_COVERAGE_FLAGS})
    target_link_libraries(fuzz_${t} PRIVATE trackbench_fuzz_support ${${t}_libs})
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzzers fuzz_${t})
  endif()
endforeach()
