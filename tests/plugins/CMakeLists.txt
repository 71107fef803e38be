# Plugins that fail on purpose, next to the example plugin (examples/plugin) that works.
add_library(test_plugin_old_abi MODULE ${PROJECT_SOURCE_DIR}/examples/plugin/polar_plugin.cpp)
target_link_libraries(test_plugin_old_abi PRIVATE trackbench::plugins)
target_compile_definitions(test_plugin_old_abi PRIVATE
  "TRACKBENCH_PLUGIN_ABI=\"trackbench 0.0.1, plugin interface 1, libstdc++ cxx11 ABI 1\"")
add_library(test_plugin_clash MODULE fixtures/clash_plugin.cpp)
target_link_libraries(test_plugin_clash PRIVATE trackbench::plugins)
add_library(test_plugin_no_entry MODULE fixtures/no_entry_point.cpp)
add_library(test_plugin_nan MODULE fixtures/nan_plugin.cpp)
target_link_libraries(test_plugin_nan PRIVATE trackbench::plugins)
add_library(test_plugin_faulty MODULE fixtures/faulty_plugin.cpp)
target_link_libraries(test_plugin_faulty PRIVATE trackbench::plugins)
foreach(t test_plugin_old_abi test_plugin_clash test_plugin_no_entry test_plugin_nan test_plugin_faulty)
  set_target_properties(${t} PROPERTIES PREFIX "")
endforeach()

trackbench_add_test(plugin_tests SOURCES plugin_cli_test.cpp LIBS trackbench_sim)
add_dependencies(plugin_tests trackbench polar_plugin test_plugin_old_abi test_plugin_clash test_plugin_no_entry test_plugin_nan test_plugin_faulty)
target_include_directories(plugin_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim)
trackbench_test_built_files(plugin_tests TRACKBENCH_EXE trackbench EXAMPLE_PLUGIN polar_plugin
  OLD_ABI_PLUGIN test_plugin_old_abi CLASH_PLUGIN test_plugin_clash NO_ENTRY_PLUGIN test_plugin_no_entry
  NAN_PLUGIN test_plugin_nan FAULTY_PLUGIN test_plugin_faulty)
